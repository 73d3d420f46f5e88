//! The README's first two commands are the ones CI runs, word for word.

#[test]
fn readme_commands_are_the_ones_ci_runs() {
    let readme = include_str!("../README.md");
    let ci = include_str!("../.ci/run");
    let block = readme.split("```sh\n").nth(1).expect("a sh block").split("```").next().unwrap();
    let commands: Vec<&str> = block.lines().filter(|l| !l.trim().is_empty()).collect();
    assert_eq!(commands.len(), 2, "the first block holds the main command and the test command");
    assert!(commands[1].starts_with("cargo test"), "the second command runs the tests: {}", commands[1]);
    for c in &commands {
        assert!(
            ci.lines().any(|l| l.trim() == *c || l.trim().starts_with(&format!("{c} "))),
            ".ci/run does not run `{c}`"
        );
    }
}
