//! A tiny SVG reader for the tests: checks the document is well formed (one `<svg>` root,
//! balanced tags, quoted attributes, known entities) and lists its elements. Used by the unit
//! tests and, through `#[path]`, by the integration tests.

#![allow(dead_code)]

/// One start or self-closing tag, with its attributes and (for `<text>`) its content.
#[derive(Debug, Clone)]
pub struct Element {
    pub tag: String,
    pub attrs: Vec<(String, String)>,
    pub text: String,
}

impl Element {
    /// An attribute's value (unescaped).
    pub fn attr(&self, key: &str) -> Option<&str> {
        self.attrs
            .iter()
            .find(|(k, _)| k == key)
            .map(|(_, v)| v.as_str())
    }

    /// An attribute parsed as a number.
    pub fn num(&self, key: &str) -> Option<f64> {
        self.attr(key).and_then(|v| v.parse().ok())
    }

    /// The `points` of a polyline or polygon.
    pub fn points(&self) -> Vec<(f64, f64)> {
        self.attr("points")
            .unwrap_or("")
            .split_whitespace()
            .filter_map(|p| {
                let (x, y) = p.split_once(',')?;
                Some((x.parse().ok()?, y.parse().ok()?))
            })
            .collect()
    }
}

fn unescape(s: &str) -> Result<String, String> {
    let mut out = String::new();
    let mut rest = s;
    while let Some(i) = rest.find('&') {
        out.push_str(&rest[..i]);
        let end = rest[i..]
            .find(';')
            .ok_or_else(|| format!("unterminated entity in {s:?}"))?;
        out.push(match &rest[i..i + end + 1] {
            "&lt;" => '<',
            "&gt;" => '>',
            "&amp;" => '&',
            "&quot;" => '"',
            "&apos;" => '\'',
            other => return Err(format!("unknown entity {other}")),
        });
        rest = &rest[i + end + 1..];
    }
    out.push_str(rest);
    Ok(out)
}

/// Parses the document; an error says what is malformed.
pub fn parse(svg: &str) -> Result<Vec<Element>, String> {
    let doc = svg.trim();
    if !doc.starts_with("<svg") {
        return Err("does not start with <svg".into());
    }
    if !doc.ends_with("</svg>") {
        return Err("does not end with </svg>".into());
    }
    let mut elements: Vec<Element> = Vec::new();
    // Open elements: (tag, index in `elements`).
    let mut stack: Vec<(String, usize)> = Vec::new();
    let mut rest = doc;
    let mut roots = 0;
    while !rest.is_empty() {
        let lt = rest.find('<').unwrap_or(rest.len());
        let text = &rest[..lt];
        if !text.trim().is_empty() {
            let (_, idx) = stack
                .last()
                .ok_or_else(|| format!("text outside the root: {text:?}"))?;
            elements[*idx].text.push_str(&unescape(text.trim())?);
        }
        rest = &rest[lt..];
        if rest.is_empty() {
            break;
        }
        let gt = rest.find('>').ok_or("unterminated tag")?;
        let tag_src = &rest[1..gt];
        rest = &rest[gt + 1..];
        if let Some(name) = tag_src.strip_prefix('/') {
            let (open, _) = stack
                .pop()
                .ok_or_else(|| format!("</{name}> closes nothing"))?;
            if open != name.trim() {
                return Err(format!("</{name}> closes <{open}>"));
            }
            continue;
        }
        let self_closing = tag_src.ends_with('/');
        let body = tag_src.trim_end_matches('/');
        let name_end = body.find(char::is_whitespace).unwrap_or(body.len());
        let name = &body[..name_end];
        if name.is_empty() || !name.chars().all(|c| c.is_ascii_alphanumeric()) {
            return Err(format!("bad tag name in <{tag_src}>"));
        }
        let mut attrs = Vec::new();
        let mut a = body[name_end..].trim_start();
        while !a.is_empty() {
            let eq = a
                .find("=\"")
                .ok_or_else(|| format!("bad attribute in <{tag_src}>"))?;
            let key = a[..eq].trim();
            let after = &a[eq + 2..];
            let close = after
                .find('"')
                .ok_or_else(|| format!("unquoted attribute in <{tag_src}>"))?;
            attrs.push((key.to_string(), unescape(&after[..close])?));
            a = after[close + 1..].trim_start();
        }
        if stack.is_empty() {
            roots += 1;
        }
        elements.push(Element {
            tag: name.to_string(),
            attrs,
            text: String::new(),
        });
        if !self_closing {
            stack.push((name.to_string(), elements.len() - 1));
        }
    }
    if let Some((open, _)) = stack.last() {
        return Err(format!("<{open}> never closed"));
    }
    if roots != 1 || elements.first().map(|e| e.tag.as_str()) != Some("svg") {
        return Err(format!("{roots} root elements"));
    }
    Ok(elements)
}

/// The elements with a given tag.
pub fn by_tag<'a>(elements: &'a [Element], tag: &str) -> Vec<&'a Element> {
    elements.iter().filter(|e| e.tag == tag).collect()
}

/// The contents of all `<text>` elements.
pub fn texts(elements: &[Element]) -> Vec<String> {
    by_tag(elements, "text")
        .into_iter()
        .map(|e| e.text.clone())
        .collect()
}

/// The number of segments (`M … l …` pairs) in the tree-edge paths.
pub fn tree_segments(elements: &[Element]) -> usize {
    by_tag(elements, "path")
        .into_iter()
        .filter(|e| e.attr("class") == Some("tree-edges"))
        .map(|e| e.attr("d").unwrap_or("").matches('l').count())
        .sum()
}
