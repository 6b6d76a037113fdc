//! The README stays true: the output it shows is what `hexaflex analyze` prints today. (Its Rust
//! code block is compiled and run as a doctest of the library.)

use assert_cmd::Command;

#[test]
fn readme_shows_the_current_analyze_output() {
    let readme = include_str!("../../../../README.md");
    let marker = "<!-- analyze-output:start -->\n```text\n";
    let start = readme.find(marker).expect("start marker") + marker.len();
    let end = readme
        .find("```\n<!-- analyze-output:end -->")
        .expect("end marker");
    let shown = &readme[start..end];
    let out = Command::cargo_bin("hexaflex")
        .unwrap()
        .arg("analyze")
        .output()
        .unwrap();
    let printed = format!(
        "{}{}",
        String::from_utf8(out.stderr).unwrap(),
        String::from_utf8(out.stdout).unwrap()
    );
    assert_eq!(
        shown.trim_end(),
        printed.trim_end(),
        "regenerate the README block from `hexaflex analyze`"
    );
}
