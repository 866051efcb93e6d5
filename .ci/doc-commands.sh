#!/usr/bin/env bash
# Run every ```sh block of a documentation page, in order, from the repository root, as a user
# following the page would; fail on the first command that fails. The page's ```text blocks
# (hardware steps, command synopses) are not run. Usage: .ci/doc-commands.sh PAGE.md ... (pages of docs/)
set -euo pipefail
cd "$(dirname "$0")/.."
[ "$#" -gt 0 ] || { echo "usage: $0 PAGE.md ... (pages of docs/)" >&2; exit 2; }
for page in "$@"; do
    script="$(mktemp)"
    # The lines between a line "```sh" and the next line "```".
    awk '/^```sh$/ { inside = 1; next } /^```/ { inside = 0 } inside' "$page" > "$script"
    if [ ! -s "$script" ]; then
        echo "error: $page has no sh block" >&2
        exit 1
    fi
    echo "--- $page: $(grep -cv '^\s*$' "$script") lines of commands"
    bash -euxo pipefail "$script"
    rm -f "$script"
done
