//! docs/extending.md cannot drift: every fenced block after a
//! `<!-- file: PATH -->` line appears verbatim in that file.

#[test]
fn tagged_blocks_of_extending_md_are_in_their_files() {
    let root = concat!(env!("CARGO_MANIFEST_DIR"), "/../..");
    let doc = std::fs::read_to_string(format!("{root}/docs/extending.md")).unwrap();
    let mut lines = doc.lines();
    let mut checked = 0;
    while let Some(line) = lines.next() {
        let Some(path) = line
            .trim()
            .strip_prefix("<!-- file:")
            .and_then(|r| r.strip_suffix("-->"))
        else {
            continue;
        };
        let path = path.trim();
        let fence = lines.next().unwrap_or_default();
        assert!(
            fence.starts_with("```"),
            "{path}: the tag must precede a fenced block"
        );
        let block: Vec<&str> = lines
            .by_ref()
            .take_while(|l| !l.starts_with("```"))
            .collect();
        let text = std::fs::read_to_string(format!("{root}/{path}"))
            .unwrap_or_else(|e| panic!("docs/extending.md names {path}: {e}"));
        let block = block.join("\n");
        assert!(
            text.contains(&block),
            "docs/extending.md: this block is not in {path}:\n{block}"
        );
        checked += 1;
    }
    assert!(checked >= 6, "only {checked} tagged blocks");
}
