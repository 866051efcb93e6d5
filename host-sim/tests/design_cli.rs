//! `twinrotor-sim design`, `tune` and `export` as a user runs them, checked against the
//! papers' numbers and against linear algebra recomputed here from the printed matrices.

mod common;
use common::{sim, stderr, stdout};

use std::path::PathBuf;

use nalgebra::{Complex, DMatrix};
use serde_json::Value;
use twinrotor_rig::{PlantKind, Rig, paper_text};
use twinrotor_sim::controllers::{dilqr_config, dilqr_paper_config};
use twinrotor_sim::tuning::{TunedConfig, TunedParams};

fn json(args: &[&str]) -> Value {
    let o = sim(args);
    assert!(o.status.success(), "{args:?}: {}", stderr(&o));
    serde_json::from_str(&stdout(&o)).expect("one JSON object")
}

fn temp(name: &str) -> PathBuf {
    std::env::temp_dir().join(format!(
        "twinrotor-design-cli-{}-{name}",
        std::process::id()
    ))
}

fn numbers(v: &Value) -> Vec<f64> {
    v.as_array()
        .expect("array")
        .iter()
        .map(|x| x.as_f64().expect("number"))
        .collect()
}

fn mat(v: &Value) -> DMatrix<f64> {
    let rows: Vec<Vec<f64>> = v.as_array().expect("rows").iter().map(numbers).collect();
    DMatrix::from_fn(rows.len(), rows[0].len(), |i, j| rows[i][j])
}

fn poles(v: &Value) -> Vec<Complex<f64>> {
    v.as_array()
        .expect("poles")
        .iter()
        .map(|p| {
            let p = numbers(p);
            assert_eq!(p.len(), 2, "[re, im]");
            Complex::new(p[0], p[1])
        })
        .collect()
}

/// Every pole of `want` has a distinct partner in `got` within `tol` relative to
/// `max(1, |pole|)`.
fn assert_same_poles(got: &[Complex<f64>], want: &[Complex<f64>], tol: f64) {
    assert_eq!(got.len(), want.len(), "{got:?} vs {want:?}");
    let mut unused: Vec<Complex<f64>> = got.to_vec();
    for w in want {
        let (i, d) = unused
            .iter()
            .enumerate()
            .map(|(i, g)| (i, (g - w).norm()))
            .min_by(|a, b| a.1.total_cmp(&b.1))
            .unwrap();
        assert!(d <= tol * w.norm().max(1.0), "{w} not in {got:?}");
        unused.remove(i);
    }
}

fn eig(m: &DMatrix<f64>) -> Vec<Complex<f64>> {
    m.complex_eigenvalues().iter().copied().collect()
}

/// (a.5) built from Taskin Table 1 (inertias J + m l², docs/taskin-trms.md §Deviations, 1).
#[allow(clippy::approx_constant)] // B_y = 0.318 is Table 1's damping, not 1/π
fn taskin_a5() -> (DMatrix<f64>, DMatrix<f64>) {
    let (jp, jy, bp, by) = (0.0384, 0.0432, 0.8, 0.318);
    let (kpp, kpy, kyy, kyp) = (0.2041, 0.0068, 0.0720, 0.0219);
    let (l, m) = (0.1857, 1.3872);
    let (ip, iy) = (jp + m * l * l, jy + m * l * l);
    let a = DMatrix::from_row_slice(
        4,
        4,
        &[
            0.0,
            0.0,
            1.0,
            0.0, //
            0.0,
            0.0,
            0.0,
            1.0, //
            0.0,
            0.0,
            -bp / ip,
            0.0, //
            0.0,
            0.0,
            0.0,
            -by / iy,
        ],
    );
    let b = DMatrix::from_row_slice(
        4,
        2,
        &[0.0, 0.0, 0.0, 0.0, kpp / ip, kpy / ip, kyp / iy, kyy / iy],
    );
    (a, b)
}

/// Eq. 11 / Eq. 12 as printed in the TRAS paper.
fn printed(plane: &str) -> DMatrix<f64> {
    let rows: [f64; 9] = match plane {
        "horizontal" => [0.0, 37.27, 0.0, 0.0, -0.22, 0.195, 0.0, 0.0, -5.68],
        _ => [0.0, 33.27, 0.0, -0.10, -0.42, 0.25, 0.0, 0.0, -1.42],
    };
    DMatrix::from_row_slice(3, 3, &rows)
}

/// Taskin (a.14).
const A14: [[f64; 6]; 2] = [
    [18.9, 1.98, 7.49, 1.53, 7.03, 0.77],
    [-2.22, 19.4, -0.45, 11.9, -0.77, 7.03],
];

#[test]
fn trms_integral_design_reproduces_a14() {
    let v = json(&[
        "design",
        "lqr",
        "--plant",
        "trms",
        "--integral",
        "--q",
        "200,150,100,200,50,50",
        "--r",
        "1,1",
        "--json",
    ]);
    for key in ["K", "poles"] {
        assert!(v.get(key).is_some(), "documented key {key}");
    }
    let k = mat(&v["K"]);
    assert_eq!(k.shape(), (2, 6));
    for (i, row) in A14.iter().enumerate() {
        for (j, paper) in row.iter().enumerate() {
            let rel = (k[(i, j)] - paper).abs() / paper.abs();
            assert!(rel < 0.005, "K[{i}][{j}] = {} vs (a.14) {paper}", k[(i, j)]);
        }
    }
    // The printed poles are those of the augmented closed loop [[A, 0], [C, 0]] − [B; 0] K.
    let (a, b) = taskin_a5();
    let mut a_aug = DMatrix::zeros(6, 6);
    a_aug.view_mut((0, 0), (4, 4)).copy_from(&a);
    a_aug[(4, 0)] = 1.0;
    a_aug[(5, 1)] = 1.0;
    let mut b_aug = DMatrix::zeros(6, 2);
    b_aug.view_mut((0, 0), (4, 2)).copy_from(&b);
    let p = poles(&v["poles"]);
    assert!(p.iter().all(|p| p.re < 0.0), "{p:?}");
    assert_same_poles(&p, &eig(&(a_aug - b_aug * &k)), 1e-4);
    // The same design is the default.
    let default = json(&["design", "lqr", "--plant", "trms", "--integral", "--json"]);
    assert_eq!(default["K"], v["K"]);
}

#[test]
fn trms_plain_design_has_four_states() {
    let v = json(&["design", "lqr", "--plant", "trms", "--json", "--r", "2,0.5"]);
    let k = mat(&v["K"]);
    assert_eq!(k.shape(), (2, 4));
    let (a, b) = taskin_a5();
    let p = poles(&v["poles"]);
    assert!(p.iter().all(|p| p.re < 0.0));
    assert_same_poles(&p, &eig(&(a - b * &k)), 1e-4);
    assert_eq!(v["integral"], false);
    // Readable text by default.
    let o = sim(&["design", "lqr", "--plant", "trms"]);
    assert!(o.status.success());
    assert!(stdout(&o).contains("closed-loop poles"), "{}", stdout(&o));
}

#[test]
fn tras_observer_poles_are_scaled_controller_poles() {
    for (plane, scale) in [("horizontal", "5"), ("vertical", "0.25"), ("vertical", "3")] {
        let v = json(&[
            "design",
            "lqr",
            "--plant",
            "tras",
            "--plane",
            plane,
            "--observer-scale",
            scale,
            "--json",
        ]);
        let s: f64 = scale.parse().unwrap();
        let a = printed(plane);
        assert_eq!(
            mat(&v["A"]),
            a,
            "designed on the printed Eq. 11/12 by default"
        );
        let b = DMatrix::from_column_slice(3, 1, &[0.0, 0.0, 1.0]);
        let c = DMatrix::from_row_slice(1, 3, &[1.0, 0.0, 0.0]);
        let k = DMatrix::from_row_slice(1, 3, &numbers(&v["K"]));
        let l = DMatrix::from_column_slice(3, 1, &numbers(&v["L"]));
        let controller: Vec<Complex<f64>> = eig(&(&a - &b * &k));
        let scaled: Vec<Complex<f64>> = controller.iter().map(|p| p * s).collect();
        assert_same_poles(&eig(&(&a - &l * &c)), &scaled, 1e-6);
        assert_same_poles(&poles(&v["observer_poles"]), &scaled, 1e-9);
        // Augmented closed loop of Eq. 20 with u = −K x + Ke x_a, x_a' = −C x (r = 0).
        let ke = v["Ke"].as_f64().unwrap();
        assert!(ke > 0.0);
        let mut closed = DMatrix::zeros(4, 4);
        closed.view_mut((0, 0), (3, 3)).copy_from(&(&a - &b * &k));
        closed[(2, 3)] = ke;
        closed[(3, 0)] = -1.0;
        let p = poles(&v["poles"]);
        assert!(p.iter().all(|p| p.re < 0.0));
        assert_same_poles(&p, &eig(&closed), 1e-6);
        // Table 2 read as diag(q, 0, 0, q).
        let q = numbers(&v["q"]);
        assert_eq!(q[1..3], [0.0, 0.0]);
        assert_eq!(q[0], q[3]);
        assert!(v.get("a_d").is_none(), "no discrete data without --dt");
    }
}

#[test]
fn tras_dt_adds_the_sampled_model_and_observer() {
    let v = json(&[
        "design",
        "lqr",
        "--plant",
        "tras",
        "--plane",
        "horizontal",
        "--observer-scale",
        "5",
        "--dt",
        "0.01",
        "--json",
    ]);
    let a = printed("horizontal");
    let a_d = mat(&v["a_d"]);
    assert!((&a_d - (&a * 0.01).exp()).norm() < 1e-9, "a_d = e^(A dt)");
    let b_d = numbers(&v["b_d"]);
    // b_d[2] = ∫₀^dt e^{−5.68 s} ds.
    assert!((b_d[2] - (1.0 - (-5.68f64 * 0.01).exp()) / 5.68).abs() < 1e-12);
    let l_d = DMatrix::from_column_slice(3, 1, &numbers(&v["l_d"]));
    let c = DMatrix::from_row_slice(1, 3, &[1.0, 0.0, 0.0]);
    let sampled: Vec<Complex<f64>> = poles(&v["observer_poles"])
        .iter()
        .map(|s| (s * 0.01).exp())
        .collect();
    assert_same_poles(&eig(&(a_d - l_d * c)), &sampled, 1e-6);
    // The linearised Table 1 model differs from Eq. 11 only within its printed precision.
    let lin = json(&[
        "design",
        "lqr",
        "--plant",
        "tras",
        "--plane",
        "horizontal",
        "--model",
        "linearised",
        "--json",
    ]);
    assert!((mat(&lin["A"]) - a).abs().max() < 0.01);
}

#[test]
fn bad_input_is_a_one_line_error() {
    for args in [
        &[
            "design",
            "lqr",
            "--plant",
            "trms",
            "--integral",
            "--q",
            "1,2,3,4,5",
        ][..],
        &["design", "lqr", "--plant", "trms", "--q", "1,2,3,4,5,6"],
        &["design", "lqr", "--plant", "trms", "--r", "-1,1"],
        &["design", "lqr", "--plant", "trms", "--r", "1,nan"],
        &["design", "lqr", "--plant", "trms", "--q", "1,-2,3,4"],
        &["design", "lqr", "--plant", "tras"],
        &[
            "design", "lqr", "--plant", "tras", "--plane", "vertical", "--r", "0",
        ],
        &[
            "design", "lqr", "--plant", "tras", "--plane", "vertical", "--r", "1,1",
        ],
        &[
            "design",
            "lqr",
            "--plant",
            "tras",
            "--plane",
            "horizontal",
            "--observer-scale",
            "-5",
        ],
        &[
            "design",
            "lqr",
            "--plant",
            "tras",
            "--plane",
            "horizontal",
            "--q",
            "0,0,0,0",
        ],
        &["design", "lqr", "--plant", "trms", "--plane", "horizontal"],
        &["tune", "--controller", "dilqr", "--plant", "trms"],
        &["tune", "--controller", "dilqr", "--scenario", "tras-square"],
        &["tune", "--controller", "dilqr", "--particles", "0"],
        &["export", "--from", "/nonexistent/tuned.json"],
    ] {
        let o = sim(args);
        assert!(!o.status.success(), "{args:?} should fail");
        let err = stderr(&o);
        assert_eq!(err.lines().count(), 1, "{args:?}: {err}");
        assert!(err.starts_with("error: "), "{args:?}: {err}");
        assert!(stdout(&o).is_empty(), "{args:?}");
    }
}

/// A tuned-parameter file holding Table 2's DILQRC weights.
const TABLE2_JSON: &str = r#"{"format": "twinrotor-tuned/1", "controller": "dilqr", "plant": "tras", "dt": 0.01,
    "parameters": {"q_h": 538.93, "r_h": 0.94, "q_v": 6097.30, "r_v": 0.16}}"#;

/// The lines of `text` that are not comments.
fn without_comment_lines(text: &str) -> Vec<&str> {
    text.lines().filter(|l| !l.starts_with('#')).collect()
}

#[test]
fn export_of_table2_is_the_paper_rig_line_for_line() {
    let file = temp("table2.json");
    std::fs::write(&file, TABLE2_JSON).unwrap();
    let out = temp("table2.toml");
    let o = sim(&[
        "export",
        "--from",
        file.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let exported = std::fs::read_to_string(&out).unwrap();
    assert!(
        exported.starts_with("# Exported by `twinrotor-sim export --from "),
        "{exported}"
    );
    // Table 2 is what the paper's rig holds: only the header is new.
    let paper = paper_text(PlantKind::Tras);
    assert_eq!(
        without_comment_lines(&exported),
        without_comment_lines(paper)
    );
    assert_eq!(
        exported.lines().filter(|l| l.starts_with('#')).count(),
        paper.lines().filter(|l| l.starts_with('#')).count() + 1
    );
    let rig = Rig::read(&out).unwrap();
    assert_eq!(rig, Rig::paper(PlantKind::Tras));
    // The simulator's DILQRC from the exported rig is the paper's, bit for bit.
    assert_eq!(
        dilqr_config(&rig, 0.01).unwrap(),
        dilqr_paper_config(0.01).unwrap()
    );
    let _ = std::fs::remove_file(file);
    let _ = std::fs::remove_file(out);
}

#[test]
fn out_rig_of_the_taskin_design_holds_the_gain() {
    let out = temp("taskin-designed.toml");
    let o = sim(&[
        "design",
        "lqr",
        "--plant",
        "trms",
        "--integral",
        "--out-rig",
        out.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let rig = Rig::read(&out).unwrap();
    let k = rig.lqr.as_ref().unwrap().k;
    for (got, paper) in k.iter().flatten().zip(A14.iter().flatten()) {
        assert!(
            (got - paper).abs() / paper.abs() < 0.005,
            "{got} vs {paper}"
        );
    }
    // Everything else is the paper's rig, comments included.
    let mut paper = Rig::paper(PlantKind::Trms);
    paper.lqr.as_mut().unwrap().k = k;
    assert_eq!(rig, paper);
    let text = std::fs::read_to_string(&out).unwrap();
    assert!(
        text.contains("m = 1.3872          # moving mass, kg"),
        "{text}"
    );
    // A heavier rig gets another gain (the design runs on the rig's [plant]).
    let heavy = temp("taskin-heavy.toml");
    let heavy_rig = Rig::paper(PlantKind::Trms).with_plant("m", 2.0).unwrap();
    std::fs::write(
        &heavy,
        heavy_rig.update_toml(paper_text(PlantKind::Trms)).unwrap(),
    )
    .unwrap();
    let o = sim(&[
        "design",
        "lqr",
        "--rig",
        heavy.to_str().unwrap(),
        "--integral",
        "--out-rig",
        out.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let redesigned = Rig::read(&out).unwrap();
    assert_eq!(redesigned.plant_get("m"), Ok(2.0));
    assert_ne!(redesigned.lqr.as_ref().unwrap().k, k);
    let _ = std::fs::remove_file(out);
    let _ = std::fs::remove_file(heavy);
}

#[test]
fn tune_with_a_fixed_seed_is_reproducible_and_exports() {
    let out = temp("tuned.json");
    let run = |seed: &str| {
        let o = sim(&[
            "tune",
            "--controller",
            "dilqr",
            "--cost",
            "iae:1,st+ov:0.1",
            "--particles",
            "4",
            "--iterations",
            "3",
            "--duration",
            "3",
            "--seed",
            seed,
            "--quiet",
            "--out",
            out.to_str().unwrap(),
        ]);
        assert!(o.status.success(), "{}", stderr(&o));
        assert!(stderr(&o).is_empty(), "--quiet: {}", stderr(&o));
        stdout(&o)
    };
    let first = run("7");
    assert_eq!(first, run("7"));
    assert_ne!(first, run("8"));
    assert!(
        first.contains("best cost: ") && first.contains("q_h"),
        "{first}"
    );

    let v: Value = serde_json::from_str(&std::fs::read_to_string(&out).unwrap()).unwrap();
    assert_eq!(v["format"], "twinrotor-tuned/1");
    assert_eq!(v["controller"], "dilqr");
    assert_eq!(v["plant"], "tras");
    assert_eq!(v["tuning"]["seed"], 8);
    assert_eq!(v["tuning"]["history"].as_array().unwrap().len(), 3);
    for name in ["q_h", "r_h", "q_v", "r_v"] {
        assert!(v["parameters"][name].as_f64().unwrap() > 0.0, "{name}");
    }
    let o = sim(&["export", "--from", out.to_str().unwrap()]);
    assert!(o.status.success(), "{}", stderr(&o));
    let text = stdout(&o);
    assert!(
        text.contains("# Tuned by PSO: cost iae,st+ov:0.1"),
        "{text}"
    );
    let rig = Rig::from_toml(&text).unwrap();
    let d = rig.dilqr.as_ref().unwrap();
    let q = |name: &str| v["parameters"][name].as_f64().unwrap();
    assert_eq!(d.horizontal.q_diag, [q("q_h"), 0.0, 0.0, q("q_h")]);
    assert_eq!((d.horizontal.r, d.vertical.r), (q("r_h"), q("r_v")));
    assert_eq!(d.vertical.q_diag, [q("q_v"), 0.0, 0.0, q("q_v")]);
    let _ = std::fs::remove_file(out);
}

#[test]
fn every_controller_exports_exactly_the_tuned_configuration() {
    for controller in ["ccpid", "fuzzy", "lqr"] {
        let out = temp(&format!("{controller}.json"));
        let o = sim(&[
            "tune",
            "--controller",
            controller,
            "--cost",
            "iae",
            "--particles",
            "3",
            "--iterations",
            "2",
            "--duration",
            "1",
            "--quiet",
            "--out",
            out.to_str().unwrap(),
        ]);
        assert!(o.status.success(), "{controller}: {}", stderr(&o));
        let rig_out = temp(&format!("{controller}.toml"));
        let o = sim(&[
            "export",
            "--from",
            out.to_str().unwrap(),
            "--out",
            rig_out.to_str().unwrap(),
        ]);
        assert!(o.status.success(), "{controller}: {}", stderr(&o));
        let exported = Rig::read(&rig_out).unwrap();
        let tuned = TunedParams::read(&out).unwrap();
        let paper = Rig::paper(exported.kind());
        // The configuration the simulator ran while tuning = the one the rig file gives.
        match tuned.config_on(paper.control.period_s, &paper).unwrap() {
            TunedConfig::Fuzzy(c) => assert_eq!(exported.fuzzy_config(), Ok(c)),
            TunedConfig::Lqr(c) => assert_eq!(exported.lqr_config(), Ok(c)),
            TunedConfig::Ccpid(c) => assert_eq!(exported.ccpid_config(), Ok(c)),
            TunedConfig::Dilqr(_) => unreachable!("not tuned here"),
        }
        if let (true, Some(lqr)) = (controller == "lqr", &exported.lqr) {
            // The file states the weights its tuned gain was designed with.
            let q: [f64; 6] = core::array::from_fn(|i| tuned.values[i]);
            assert_eq!(
                (lqr.q_diag, lqr.r_diag),
                (Some(q), Some([1.0, 1.0])),
                "{controller}"
            );
        }
        assert_ne!(
            exported, paper,
            "{controller}: the tuned values reached the file"
        );
        let _ = std::fs::remove_file(out);
        let _ = std::fs::remove_file(rig_out);
    }
}

#[test]
fn rig_mistakes_are_one_line_errors() {
    let table2 = temp("table2-for-trms.json");
    std::fs::write(&table2, TABLE2_JSON).unwrap();
    let bad = temp("negative-mass.toml");
    std::fs::write(
        &bad,
        paper_text(PlantKind::Trms).replace("m = 1.3872", "m = -1.3872"),
    )
    .unwrap();
    let trms_rig = "../rigs/taskin-quanser-2dof.toml";
    for (args, expected) in [
        (
            vec!["run", "--rig", bad.to_str().unwrap()],
            "[plant] m = -1.3872",
        ),
        (
            vec!["run", "--rig", "/nonexistent/rig.toml"],
            "cannot read /nonexistent/rig.toml",
        ),
        (
            vec!["run", "--controller", "dilqr", "--rig", trms_rig],
            "designed for the tras, not the trms",
        ),
        (
            vec![
                "export",
                "--from",
                table2.to_str().unwrap(),
                "--rig",
                trms_rig,
            ],
            "describes a trms",
        ),
        (
            vec![
                "design",
                "lqr",
                "--plant",
                "trms",
                "--out-rig",
                "/tmp/x.toml",
            ],
            "add --integral",
        ),
        (
            vec![
                "tune",
                "--controller",
                "fuzzy",
                "--rig",
                bad.to_str().unwrap(),
            ],
            "[plant] m",
        ),
        (vec!["robust", "--rig", bad.to_str().unwrap()], "[plant] m"),
        (
            vec![
                "pil",
                "--controller",
                "fuzzy",
                "--rig",
                bad.to_str().unwrap(),
            ],
            "[plant] m",
        ),
    ] {
        let o = sim(&args);
        assert!(!o.status.success(), "{args:?} should fail");
        let err = stderr(&o);
        assert_eq!(err.lines().count(), 1, "{args:?}: {err}");
        assert!(
            err.starts_with("error: ") && err.contains(expected),
            "{args:?}: {err}"
        );
    }
    let _ = std::fs::remove_file(table2);
    let _ = std::fs::remove_file(bad);
}

#[test]
fn run_on_a_rig_file_uses_its_plant() {
    // The paper's rig as a file gives the same run as no --rig; a heavier one another.
    let json = |args: &[&str]| -> Value {
        let o = sim(args);
        assert!(o.status.success(), "{args:?}: {}", stderr(&o));
        serde_json::from_str(&stdout(&o)).unwrap()
    };
    let base = ["run", "--controller", "lqr", "--duration", "5", "--json"];
    let paper = json(&base);
    let with_file = json(&[&base[..], &["--rig", "../rigs/taskin-quanser-2dof.toml"]].concat());
    assert_eq!(paper, with_file);
    let heavy = temp("heavy-run.toml");
    let rig = Rig::paper(PlantKind::Trms).with_plant("m", 1.6).unwrap();
    std::fs::write(&heavy, rig.to_toml()).unwrap();
    let heavier = json(&[&base[..], &["--rig", heavy.to_str().unwrap()]].concat());
    assert_ne!(paper["axes"], heavier["axes"]);
    let _ = std::fs::remove_file(heavy);
}

#[test]
fn out_rig_states_the_weights_its_gain_was_designed_with() {
    let out = temp("taskin-weights.toml");
    let o = sim(&[
        "design",
        "lqr",
        "--plant",
        "trms",
        "--integral",
        "--q",
        "100,100,50,50,20,20",
        "--r",
        "2,2",
        "--out-rig",
        out.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let lqr = Rig::read(&out).unwrap().lqr.unwrap();
    assert_eq!(lqr.q_diag, Some([100.0, 100.0, 50.0, 50.0, 20.0, 20.0]));
    assert_eq!(lqr.r_diag, Some([2.0, 2.0]));
    // The paper's weights give the paper's gain: these others give a smaller one.
    assert!(lqr.k[0][0] < Rig::paper(PlantKind::Trms).lqr.unwrap().k[0][0]);
    let _ = std::fs::remove_file(out);
}
