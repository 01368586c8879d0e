//! mdBook anchors around report.md's sections, so the book includes a report's tables from
//! the generated file (`{{#include ../../reports/oscillator/report.md:gaps-to-the-qp-optimum}}`)
//! instead of retyping them. The markers are HTML comments: invisible where the report is
//! rendered as Markdown, and dropped by mdBook's include.

/// The anchor name of a `## ` heading: its words, lower case, joined by `-`
/// ("Gaps to the QP optimum" → `gaps-to-the-qp-optimum`; "The paper's figures" →
/// `the-paper-s-figures`).
pub fn anchor_name(heading: &str) -> String {
    let mut name = String::new();
    for word in heading
        .split(|c: char| !c.is_ascii_alphanumeric())
        .filter(|w| !w.is_empty())
    {
        if !name.is_empty() {
            name.push('-');
        }
        name.push_str(&word.to_ascii_lowercase());
    }
    name
}

/// `md` with every level-two section (a line starting `## `, outside fenced code) wrapped in
/// `<!-- ANCHOR: name -->` … `<!-- ANCHOR_END: name -->`. A name that repeats gets `-2`, `-3`, …
pub fn anchor_sections(md: &str) -> String {
    let mut out = String::with_capacity(md.len() + 64 * 16);
    let mut open: Option<String> = None;
    let mut seen: Vec<String> = Vec::new();
    let mut in_fence = false;
    for line in md.split_inclusive('\n') {
        if line.trim_start().starts_with("```") {
            in_fence = !in_fence;
        }
        if let Some(heading) = line.strip_prefix("## ").filter(|_| !in_fence) {
            if let Some(name) = open.take() {
                close(&mut out, &name);
            }
            let base = anchor_name(heading);
            let count = seen.iter().filter(|s| **s == base).count();
            seen.push(base.clone());
            let name = if count == 0 {
                base
            } else {
                format!("{base}-{}", count + 1)
            };
            out.push_str(&format!("<!-- ANCHOR: {name} -->\n"));
            open = Some(name);
        }
        out.push_str(line);
    }
    if let Some(name) = open {
        close(&mut out, &name);
    }
    out
}

fn close(out: &mut String, name: &str) {
    if !out.ends_with('\n') {
        out.push('\n');
    }
    out.push_str(&format!("<!-- ANCHOR_END: {name} -->\n"));
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_are_the_heading_words() {
        assert_eq!(
            anchor_name("Gaps to the QP optimum\n"),
            "gaps-to-the-qp-optimum"
        );
        assert_eq!(
            anchor_name("The paper's figures beside ours"),
            "the-paper-s-figures-beside-ours"
        );
        assert_eq!(anchor_name("Gap checks"), "gap-checks");
    }

    #[test]
    fn every_section_is_wrapped_once_and_code_is_left_alone() {
        let md = "# Title\n\nintro\n\n## A b\n\ntext\n```\n## not a heading\n```\n## A b\n\nmore\n";
        let out = anchor_sections(md);
        assert_eq!(
            out,
            "# Title\n\nintro\n\n<!-- ANCHOR: a-b -->\n## A b\n\ntext\n```\n## not a heading\n```\n\
             <!-- ANCHOR_END: a-b -->\n<!-- ANCHOR: a-b-2 -->\n## A b\n\nmore\n<!-- ANCHOR_END: a-b-2 -->\n"
        );
        // Without the markers the text is unchanged.
        let stripped: String = out
            .split_inclusive('\n')
            .filter(|l| !l.starts_with("<!-- ANCHOR"))
            .collect();
        assert_eq!(stripped, md);
    }
}
