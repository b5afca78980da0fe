//! Stage one of loading: XML text → a tree of [`Node`]s that remember the line
//! and column of every element, attribute and text run, and whether anyone read
//! them. Stage two (`build`) reads the tree through the typed getters here; what
//! nobody read is reported by [`Document::unread`] as a [`Warning`].
//!
//! Tolerated: a UTF-8 BOM, an XML declaration, comments anywhere, CRLF and tabs,
//! text split by comments, `id = "3"` with spaces, empty elements.

use super::error::{Location, SceneError, Warning};
use quick_xml::events::Event;
use std::cell::Cell;
use std::path::{Path, PathBuf};

/// Deepest element nesting accepted (real scenes use 4).
pub const MAX_DEPTH: usize = 64;

/// A line and column (1-based) in the file a [`Document`] was read from.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Pos {
    pub line: u32,
    pub column: u32,
}

/// An attribute with its position and a read mark.
#[derive(Debug)]
pub struct Attr {
    pub name: String,
    pub value: String,
    pub pos: Pos,
    used: Cell<bool>,
}

/// An element: name, attributes, child elements and its concatenated text.
#[derive(Debug)]
pub struct Node {
    pub name: String,
    pub pos: Pos,
    pub attrs: Vec<Attr>,
    pub children: Vec<Node>,
    /// All character data directly inside this element, concatenated.
    pub text: String,
    /// Position of the first non-blank character of `text` (else the element's).
    pub text_pos: Pos,
    /// The parent's label (`Mesh 3`), empty for the root.
    pub owner: String,
    used: Cell<bool>,
}

/// A parsed XML file.
#[derive(Debug)]
pub struct Document {
    pub file: PathBuf,
    pub root: Node,
}

/// Maps byte offsets to line/column in O(1) amortised time for offsets that
/// grow along a line (the parser's order): the column of the last offset
/// asked for is remembered, so a line of `n` elements costs O(n), not O(n²),
/// characters counted.
struct LineIndex<'a> {
    src: &'a str,
    starts: Vec<usize>,
    /// The last offset located and its (0-based) character column.
    last: Cell<(usize, usize)>,
    /// Bytes scanned for columns so far (the cost the cache bounds; read by tests).
    scanned: Cell<usize>,
}

impl<'a> LineIndex<'a> {
    fn new(src: &'a str) -> Self {
        let mut starts = vec![0];
        starts.extend(src.match_indices('\n').map(|(i, _)| i + 1));
        LineIndex {
            src,
            starts,
            last: Cell::new((0, 0)),
            scanned: Cell::new(0),
        }
    }

    fn pos(&self, offset: usize) -> Pos {
        let offset = offset.min(self.src.len());
        let line = self.starts.partition_point(|&s| s <= offset).max(1);
        let start = self.starts[line - 1];
        // Count from the last located offset when it lies on this line (forwards
        // or, for an attribute located before its element, backwards), else
        // from the line's start.
        let (last, last_column) = self.last.get();
        let chars = |a: usize, b: usize| {
            self.scanned.set(self.scanned.get() + (b - a));
            self.src.get(a..b).map_or(b - a, |s| s.chars().count())
        };
        let column = if last >= start && last <= offset {
            last_column + chars(last, offset)
        } else if last > offset && last - offset < offset - start && last_column > 0 {
            last_column.saturating_sub(chars(offset, last))
        } else {
            chars(start, offset)
        };
        self.last.set((offset, column));
        Pos {
            line: line as u32,
            column: column as u32 + 1,
        }
    }
}

fn predefined_entity(name: &str) -> Option<char> {
    Some(match name {
        "lt" => '<',
        "gt" => '>',
        "amp" => '&',
        "quot" => '"',
        "apos" => '\'',
        _ => return None,
    })
}

impl Document {
    /// Parses `src` (the contents of `file`). Errors carry the location where
    /// the XML stopped making sense.
    pub fn parse(file: &Path, src: &str) -> Result<Document, SceneError> {
        let src = src.strip_prefix('\u{feff}').unwrap_or(src);
        let lines = LineIndex::new(src);
        let err = |offset: usize, message: String| SceneError {
            location: location(file, lines.pos(offset)),
            message,
        };
        let mut reader = quick_xml::Reader::from_str(src);
        let config = reader.config_mut();
        config.trim_text(false);
        config.check_end_names = true;
        config.expand_empty_elements = false;

        let mut stack: Vec<Node> = Vec::new();
        let mut root: Option<Node> = None;
        loop {
            let start = reader.buffer_position() as usize;
            let event = reader.read_event().map_err(|e| {
                err(
                    reader.error_position() as usize,
                    format!("malformed XML: {e}"),
                )
            })?;
            match event {
                Event::Start(e) => {
                    if stack.len() >= MAX_DEPTH {
                        return Err(err(
                            start,
                            format!("elements nested deeper than {MAX_DEPTH}"),
                        ));
                    }
                    stack.push(open_element(&e, start, &lines, &err)?)
                }
                Event::Empty(e) => {
                    let node = open_element(&e, start, &lines, &err)?;
                    attach(&mut stack, &mut root, node, || {
                        err(start, "more than one root element".into())
                    })?;
                }
                Event::End(_) => {
                    let node = stack
                        .pop()
                        .ok_or_else(|| err(start, "unexpected closing tag".into()))?;
                    attach(&mut stack, &mut root, node, || {
                        err(start, "more than one root element".into())
                    })?;
                }
                Event::Text(t) => {
                    let content = t.xml10_content();
                    add_text(&mut stack, &content, lines.pos(start), |s| {
                        err(start, format!("text outside the root element: {s:?}"))
                    })?;
                }
                Event::CData(t) => {
                    let content = t.xml10_content().into_owned();
                    add_text(&mut stack, &content, lines.pos(start), |s| {
                        err(start, format!("text outside the root element: {s:?}"))
                    })?;
                }
                Event::GeneralRef(r) => {
                    let c = if r.is_char_ref() {
                        r.resolve_char_ref().ok().flatten()
                    } else {
                        predefined_entity(&r)
                    };
                    let c = c.ok_or_else(|| err(start, format!("unknown entity &{};", &*r)))?;
                    add_text(&mut stack, &c.to_string(), lines.pos(start), |s| {
                        err(start, format!("text outside the root element: {s:?}"))
                    })?;
                }
                Event::Comment(_) | Event::Decl(_) | Event::PI(_) | Event::DocType(_) => {}
                Event::Eof => break,
            }
        }
        if let Some(open) = stack.last() {
            return Err(SceneError {
                location: location(file, open.pos),
                message: format!("<{}> is never closed (file ends early)", open.name),
            });
        }
        let root = root.ok_or_else(|| err(0, "no root element".into()))?;
        root.used.set(true);
        Ok(Document {
            file: file.to_path_buf(),
            root,
        })
    }

    /// The location of `pos` in this document.
    pub fn loc(&self, pos: Pos) -> Location {
        location(&self.file, pos)
    }

    /// An error at `pos`.
    pub fn error(&self, pos: Pos, message: impl Into<String>) -> SceneError {
        SceneError {
            location: self.loc(pos),
            message: message.into(),
        }
    }

    /// Every element and attribute that no getter read, in document order.
    pub fn unread(&self) -> Vec<Warning> {
        let mut out = Vec::new();
        self.collect_unread(&self.root, &mut out);
        out
    }

    fn collect_unread(&self, node: &Node, out: &mut Vec<Warning>) {
        for a in &node.attrs {
            // An id nobody refers to is not a mistake.
            if !a.used.get() && a.name != "id" {
                out.push(Warning {
                    location: self.loc(a.pos),
                    message: format!(
                        "<{}>: attribute {}=\"{}\" ignored",
                        node.name, a.name, a.value
                    ),
                });
            }
        }
        for c in &node.children {
            if c.used.get() {
                self.collect_unread(c, out);
            } else {
                out.push(Warning {
                    location: self.loc(c.pos),
                    message: format!(
                        "<{}> ignored (unknown or unused here, inside <{}>)",
                        c.name, node.name
                    ),
                });
            }
        }
    }
}

/// Builds the node for a start (or empty) tag that begins at byte `start`.
fn open_element(
    e: &quick_xml::events::BytesStart<'_>,
    start: usize,
    lines: &LineIndex<'_>,
    err: &dyn Fn(usize, String) -> SceneError,
) -> Result<Node, SceneError> {
    let raw: &str = e;
    let name = e.name().as_ref().to_string();
    let mut attrs = Vec::new();
    let mut search_from = name.len();
    for a in e.attributes() {
        let a = a.map_err(|x| err(start, format!("<{name}>: bad attribute: {x}")))?;
        let key = a.key.as_ref().to_string();
        let value = a
            .normalized_value(quick_xml::XmlVersion::Implicit1_0)
            .map_err(|x| err(start, format!("<{name}>: bad attribute value: {x}")))?
            .into_owned();
        let rel = raw
            .get(search_from..)
            .and_then(|s| s.find(key.as_str()))
            .map(|i| i + search_from);
        if let Some(r) = rel {
            search_from = r + key.len();
        }
        attrs.push(Attr {
            pos: lines.pos(start + 1 + rel.unwrap_or(0)),
            name: key,
            value,
            used: Cell::new(false),
        });
    }
    let pos = lines.pos(start);
    Ok(Node {
        name,
        pos,
        attrs,
        children: Vec::new(),
        text: String::new(),
        text_pos: pos,
        owner: String::new(),
        used: Cell::new(false),
    })
}

fn location(file: &Path, pos: Pos) -> Location {
    Location {
        file: file.to_path_buf(),
        line: pos.line,
        column: pos.column,
    }
}

fn attach(
    stack: &mut [Node],
    root: &mut Option<Node>,
    mut node: Node,
    two_roots: impl FnOnce() -> SceneError,
) -> Result<(), SceneError> {
    match stack.last_mut() {
        Some(parent) => {
            node.owner = parent.label();
            parent.children.push(node)
        }
        None if root.is_none() => *root = Some(node),
        None => return Err(two_roots()),
    }
    Ok(())
}

fn add_text(
    stack: &mut [Node],
    content: &str,
    pos: Pos,
    outside: impl FnOnce(&str) -> SceneError,
) -> Result<(), SceneError> {
    match stack.last_mut() {
        Some(node) => {
            if node.text.trim().is_empty() && !content.trim().is_empty() {
                let lead = content.len() - content.trim_start().len();
                let mut p = pos;
                for ch in content[..lead].chars() {
                    if ch == '\n' {
                        p.line += 1;
                        p.column = 1;
                    } else {
                        p.column += 1;
                    }
                }
                node.text_pos = p;
            }
            node.text.push_str(content);
            Ok(())
        }
        None if content.trim().is_empty() => Ok(()),
        None => Err(outside(content.trim())),
    }
}

impl Node {
    /// Marks this element as read.
    pub fn mark(&self) -> &Node {
        self.used.set(true);
        self
    }

    pub fn is_used(&self) -> bool {
        self.used.get()
    }

    /// The first child element called `name`, marked as read.
    pub fn child(&self, name: &str) -> Option<&Node> {
        self.children
            .iter()
            .find(|c| c.name == name)
            .map(Node::mark)
    }

    /// The first child element called `name`, without marking it.
    pub fn find(&self, name: &str) -> Option<&Node> {
        self.children.iter().find(|c| c.name == name)
    }

    /// All child elements called `name`, marked as read.
    pub fn children_named<'a>(&'a self, name: &'a str) -> impl Iterator<Item = &'a Node> + 'a {
        self.children
            .iter()
            .filter(move |c| c.name == name)
            .map(Node::mark)
    }

    /// The value of attribute `name` (trimmed), marked as read.
    pub fn attr(&self, name: &str) -> Option<&Attr> {
        self.attrs
            .iter()
            .find(|a| a.name == name)
            .inspect(|a| a.used.set(true))
    }

    pub fn attr_str(&self, name: &str) -> Option<&str> {
        self.attr(name).map(|a| a.value.trim())
    }

    /// The trimmed text content.
    pub fn text(&self) -> &str {
        self.text.trim()
    }

    /// `Element id` as used in messages, e.g. `Mesh 3` or `Camera`.
    pub fn label(&self) -> String {
        match self.attrs.iter().find(|a| a.name == "id") {
            Some(a) => format!("{} {}", self.name, a.value.trim()),
            None => self.name.clone(),
        }
    }

    /// The label with its owner when the owner is an object, not a list:
    /// `Mesh 3: Faces`, `Camera 1: ImageResolution`, but `Material 2`.
    pub fn full_label(&self) -> String {
        const LISTS: [&str; 10] = [
            "",
            "Scene",
            "Cameras",
            "Lights",
            "Materials",
            "Textures",
            "Transformations",
            "Objects",
            "BRDFs",
            "Images",
        ];
        if LISTS.contains(&self.owner.as_str()) {
            self.label()
        } else {
            format!("{}: {}", self.owner, self.label())
        }
    }

    /// The `id` attribute, marked as read.
    pub fn id(&self) -> Option<&str> {
        self.attr_str("id")
    }
}

/// Splits a list of numbers or words on whitespace and commas.
pub fn tokens(s: &str) -> impl Iterator<Item = &str> {
    s.split(|c: char| c.is_whitespace() || c == ',')
        .filter(|t| !t.is_empty())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn parse(src: &str) -> Result<Document, SceneError> {
        Document::parse(Path::new("t.xml"), src)
    }

    #[test]
    fn positions_of_elements_attributes_and_text() {
        let d = parse("<Scene>\r\n\t<Mesh  id = \"3\" x='1'>\r\n   <!-- c -->\r\n    1 2\r\n  3</Mesh>\r\n</Scene>").unwrap();
        let mesh = &d.root.children[0];
        assert_eq!(mesh.pos, Pos { line: 2, column: 2 });
        assert_eq!(mesh.attrs[0].pos, Pos { line: 2, column: 9 });
        assert_eq!(
            mesh.attrs[1].pos,
            Pos {
                line: 2,
                column: 18
            }
        );
        assert_eq!(mesh.attrs[0].value, "3");
        assert_eq!(mesh.text_pos, Pos { line: 4, column: 5 });
        assert_eq!(tokens(mesh.text()).collect::<Vec<_>>(), ["1", "2", "3"]);
        assert_eq!(mesh.owner, "Scene");
    }

    #[test]
    fn unread_reports_elements_and_attributes_but_not_ids() {
        let d = parse("<Scene><A id=\"1\" b=\"2\"><C/></A><D/></Scene>").unwrap();
        let a = d.root.child("A").unwrap();
        assert!(a.child("Missing").is_none());
        let w: Vec<String> = d.unread().iter().map(|w| w.to_string()).collect();
        assert_eq!(w.len(), 3, "{w:?}");
        assert!(
            w[0].contains("b=\"2\"") && w[1].contains("<C>") && w[2].contains("<D>"),
            "{w:?}"
        );
        assert!(w[2].starts_with("t.xml:1:"), "{w:?}");
    }

    #[test]
    fn locating_along_one_long_line_is_linear() {
        let line: String = (0..2000).map(|_| "<Ä x=\"1\"/>").collect();
        let lines = LineIndex::new(&line);
        let offsets: Vec<usize> = line.match_indices('<').map(|(i, _)| i).collect();
        for (k, &o) in offsets.iter().enumerate() {
            let p = lines.pos(o);
            assert_eq!((p.line, p.column), (1, 10 * k as u32 + 1));
        }
        // Each byte is scanned once, not once per element before it.
        assert!(lines.scanned.get() <= line.len(), "{}", lines.scanned.get());
        // Going back (an element located after its attributes) is right and cheap.
        let before = lines.scanned.get();
        for &o in &offsets[..50] {
            assert_eq!(lines.pos(o + 4).column, lines.pos(o).column + 3);
        }
        assert!(
            lines.scanned.get() - before <= 50 * 20,
            "{}",
            lines.scanned.get()
        );
        assert_eq!(lines.pos(offsets[3] + 4).column, 34);
        let two = LineIndex::new("ab\ncd");
        assert_eq!(two.pos(4), Pos { line: 2, column: 2 });
        assert_eq!(two.pos(1), Pos { line: 1, column: 2 });
    }

    #[test]
    fn entities_cdata_and_bom() {
        let d = parse("\u{feff}<Scene>a&lt;b&#65;<![CDATA[<x>]]></Scene>").unwrap();
        assert_eq!(d.root.text(), "a<bA<x>");
        let e = parse("<Scene><A></B></Scene>").unwrap_err();
        assert!(e.message.contains("malformed"), "{e}");
        let e = parse("<Scene><A>").unwrap_err();
        assert_eq!((e.location.line, e.location.column), (1, 8), "{e}");
    }
}
