//! `twinrotor-sim reproduce all`, the whole command, in-process: every file is written and
//! non-empty.
//!
//! Its run time is not asserted here (a timed assertion depends on the machine's load). It is
//! measured with `cargo build -p twinrotor-sim && time target/debug/twinrotor-sim reproduce all
//! --out target/reproduction` (the dev profile is optimised, see the workspace manifest): on
//! the project's 2-core machine about 0.5 s wall and 0.3 s CPU.

use std::path::PathBuf;

use twinrotor_sim::cli::reproduce::{Args, Which, execute};

/// The files `reproduce all` writes, by name.
const FILES: [&str; 25] = [
    "README.md",
    "taskin-table4.md",
    "taskin-table4.csv",
    "taskin-disturbance.md",
    "taskin-disturbance.csv",
    "tras-table3.md",
    "tras-table3.csv",
    "tras-table4.md",
    "tras-table4.csv",
    "tras-table5.md",
    "tras-table5.csv",
    "tras-table6.md",
    "tras-table6.csv",
    "taskin-fig6.svg",
    "taskin-fig7.svg",
    "taskin-fig8.svg",
    "taskin-fig9.svg",
    "taskin-fig10.svg",
    "taskin-fuzzy-chatter.svg",
    "tras-fig6.svg",
    "tras-fig7.svg",
    "tras-fig8.svg",
    "tras-fig9.svg",
    "tras-fig10.svg",
    "tras-fig11.svg",
];

fn fresh_dir() -> PathBuf {
    let nanos = std::time::SystemTime::now()
        .duration_since(std::time::UNIX_EPOCH)
        .map_or(0, |d| d.as_nanos());
    std::env::temp_dir().join(format!(
        "twinrotor-reproduce-{}-{nanos}",
        std::process::id()
    ))
}

#[test]
fn reproduce_all_writes_every_file() {
    let out = fresh_dir().join("nested/reproduction");
    let args = Args {
        which: Which::All,
        out: out.clone(),
        json: false,
    };
    execute(&args).expect("reproduce all succeeds");

    let mut names: Vec<String> = std::fs::read_dir(&out)
        .expect("output directory")
        .map(|e| e.expect("entry").file_name().to_string_lossy().into_owned())
        .collect();
    names.sort();
    let mut expected: Vec<String> = FILES.iter().map(|s| s.to_string()).collect();
    expected.sort();
    assert_eq!(names, expected);

    let read = |name: &str| std::fs::read_to_string(out.join(name)).expect(name);
    for name in FILES {
        let text = read(name);
        assert!(!text.trim().is_empty(), "{name} is empty");
        if name.ends_with(".svg") {
            assert!(
                text.contains("<svg") && text.trim_end().ends_with("</svg>"),
                "{name}"
            );
            assert!(text.contains("time t (s)"), "{name}: x axis label");
            assert!(text.contains("(rad)") || text.contains("(V)") || text.contains("normalised"));
        }
    }
    for table in [
        "taskin-table4",
        "tras-table3",
        "tras-table4",
        "tras-table5",
        "tras-table6",
    ] {
        let csv = read(&format!("{table}.csv"));
        assert_eq!(
            csv.lines().next(),
            Some("quantity,case,axis,controller,paper,ours,difference")
        );
        let md = read(&format!("{table}.md"));
        assert!(md.contains("| quantity | case | axis | controller | paper | ours | difference |"));
        assert!(!md.contains("NO REASON RECORDED"), "{table}");
    }
    assert_eq!(read("taskin-table4.csv").lines().count(), 1 + 60);
    for table in ["tras-table3", "tras-table4", "tras-table5", "tras-table6"] {
        assert_eq!(
            read(&format!("{table}.csv")).lines().count(),
            1 + 12,
            "{table}"
        );
    }

    let readme = read("README.md");
    for name in FILES.iter().filter(|n| **n != "README.md") {
        assert!(
            readme.contains(&format!("]({name})")),
            "README links {name}"
        );
    }
    assert!(!readme.contains("NO REASON RECORDED"));
    assert!(readme.contains("added to the plant output"));
    assert!(readme.contains("50 s"));

    std::fs::remove_dir_all(out.parent().and_then(|p| p.parent()).unwrap_or(&out)).ok();
}

#[test]
fn a_bad_output_directory_is_an_error_not_a_panic() {
    let file = fresh_dir();
    std::fs::write(&file, "not a directory").expect("temp file");
    let args = Args {
        which: Which::Tras,
        out: file.join("sub"),
        json: false,
    };
    let err = execute(&args)
        .expect_err("cannot write under a file")
        .to_string();
    assert!(err.contains("cannot create"), "{err}");
    std::fs::remove_file(&file).ok();
}
