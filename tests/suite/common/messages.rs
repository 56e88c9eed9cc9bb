//! The message patterns of `scenes/README.md` ("Every message, by pattern"): each line of
//! its `text` block is a message form, `…` standing for any text.

/// The patterns listed in `scenes/README.md`.
pub fn readme_message_patterns() -> Vec<String> {
    let readme = std::fs::read_to_string("scenes/README.md").expect("scenes/README.md");
    let section = readme.split("### Every message, by pattern").nth(1).expect("the section");
    let block = section.split("```text\n").nth(1).and_then(|b| b.split("```").next()).expect("its text block");
    block.lines().filter(|l| !l.is_empty()).map(str::to_string).collect()
}

/// The message of an error line without its `FILE:LINE:COLUMN: ` or `FILE: ` location.
pub fn without_location(message: &str) -> &str {
    message.split_once(": ").map_or(message, |(_, rest)| rest)
}

/// True when `message` has the form `pattern` (`…` matches any text, possibly empty).
pub fn matches_pattern(message: &str, pattern: &str) -> bool {
    let pieces: Vec<&str> = pattern.split('…').collect();
    let (first, last) = (pieces[0], pieces[pieces.len() - 1]);
    if pieces.len() == 1 {
        return message == pattern;
    }
    let Some(mut rest) = message.strip_prefix(first) else { return false };
    for piece in &pieces[1..pieces.len() - 1] {
        match rest.find(piece) {
            Some(at) => rest = &rest[at + piece.len()..],
            None => return false,
        }
    }
    rest.ends_with(last)
}

/// The README pattern a message (location removed) has, if any.
pub fn readme_pattern_of<'a>(message: &str, patterns: &'a [String]) -> Option<&'a str> {
    let message = without_location(message);
    patterns.iter().map(String::as_str).find(|pattern| matches_pattern(message, pattern))
}
