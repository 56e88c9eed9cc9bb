//! The documents a clone has point only at files a clone has: every relative Markdown link
//! and every backticked relative path (`docs/model.md`, `../x`) in README.md, docs/*.md and
//! scenes/README.md resolves to a file or folder in the repository.

use std::path::{Path, PathBuf};

fn documents() -> Vec<PathBuf> {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let mut files = vec![root.join("README.md"), root.join("scenes/README.md")];
    let mut docs: Vec<PathBuf> = std::fs::read_dir(root.join("docs")).unwrap().flatten().map(|e| e.path()).filter(|p| p.extension().is_some_and(|e| e == "md")).collect();
    docs.sort();
    files.extend(docs);
    files
}

/// Targets of `[text](target)` that are not URLs or in-page anchors, without their `#anchor`.
fn markdown_links(text: &str) -> Vec<String> {
    text.match_indices("](")
        .filter_map(|(at, _)| text[at + 2..].split_once(')').map(|(target, _)| target.trim().to_string()))
        .filter(|target| !target.is_empty() && !target.starts_with('#') && !target.contains("://") && !target.starts_with("mailto:"))
        .map(|target| target.split('#').next().unwrap_or_default().to_string())
        .collect()
}

/// Backticked spans that name a repository path: a relative path with a folder and a file
/// extension of the repository's kinds, or anything starting with `../`.
fn backticked_paths(text: &str) -> Vec<String> {
    let kinds = [".md", ".toml", ".rs", ".png", ".py", ".sh"];
    text.split('`')
        .skip(1)
        .step_by(2)
        .filter(|span| !span.contains(char::is_whitespace) && !span.contains('*') && !span.starts_with("out/") && !span.starts_with('/'))
        .filter(|span| span.starts_with("../") || (span.contains('/') && kinds.iter().any(|k| span.ends_with(k))))
        .map(|span| span.split(':').next().unwrap_or(span).to_string())
        .collect()
}

#[test]
fn every_relative_link_in_the_documents_resolves_inside_the_repository() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).canonicalize().unwrap();
    let mut broken = Vec::new();
    let mut checked = 0;
    for document in documents() {
        let text = std::fs::read_to_string(&document).unwrap();
        let folder = document.parent().unwrap();
        for target in markdown_links(&text).into_iter().chain(backticked_paths(&text)) {
            checked += 1;
            // Markdown links resolve from the document's folder; backticked paths from it or
            // from the repository's root (how the documents name files).
            let found = [folder.join(&target), root.join(&target)]
                .iter()
                .filter_map(|candidate| candidate.canonicalize().ok())
                .any(|resolved| resolved.starts_with(&root));
            if !found {
                broken.push(format!("{}: {target}", document.strip_prefix(&root).unwrap_or(&document).display()));
            }
        }
    }
    assert!(checked > 50, "only {checked} links found");
    assert!(broken.is_empty(), "links to nothing in the repository:\n{}", broken.join("\n"));
}
