//! The XML layer: parsing with positions, `default` and `$name` substitution, `include`
//! (with cycle detection) and `path` (the search path for files), into a tree of
//! [`Element`]s that remember where they came from.
//!
//! Files a scene names are found as Mitsuba 3's file resolver finds them: a relative name
//! is tried in the folder of the file that names it, then in the `<path>` folders (the
//! last declared first, from whichever file declared them), then in the folder of the
//! scene file loaded.

use std::cell::{Cell, RefCell};
use std::collections::HashMap;
use std::path::{Path, PathBuf};
use std::rc::Rc;

use crate::error::{Position, SceneFileError};
use crate::inputs::Inputs;

/// Tags of plugin objects.
pub(crate) const OBJECT_TAGS: &[&str] = &[
    "bsdf",
    "texture",
    "emitter",
    "shape",
    "film",
    "sampler",
    "rfilter",
    "sensor",
    "integrator",
];

/// Deepest element nesting accepted (Mitsuba scenes nest a handful of levels).
const MAX_DEPTH: usize = 64;
/// Deepest chain of includes accepted.
const MAX_INCLUDE_DEPTH: usize = 32;

/// Positions of byte offsets in one file's text, found by counting on from the last one
/// asked for: the parser asks in document order, so a file costs one pass over its text
/// (counting from the start for each element made a file of n elements cost n^2).
struct Positions<'t> {
    text: &'t str,
    last: Cell<(usize, Position)>,
}

impl<'t> Positions<'t> {
    fn new(text: &'t str) -> Positions<'t> {
        Positions {
            text,
            last: Cell::new((0, Position { line: 1, column: 1 })),
        }
    }

    /// The position of byte `offset` (clamped to the end of the text), as
    /// [`Position::of_offset`] counts it.
    fn of(&self, offset: usize) -> Position {
        let mut offset = offset.min(self.text.len());
        while !self.text.is_char_boundary(offset) {
            offset -= 1;
        }
        let (from, mut p) = self.last.get();
        if offset < from {
            p = Position::of_offset(self.text, offset);
        } else {
            for c in self.text[from..offset].chars() {
                if c == '\n' {
                    p.line += 1;
                    p.column = 1;
                } else {
                    p.column += 1;
                }
            }
        }
        self.last.set((offset, p));
        p
    }
}

/// A file the scene was read from.
#[derive(Debug)]
pub(crate) struct SourceFile {
    /// The path as shown in messages.
    pub name: String,
    /// The folder relative paths inside it are resolved against.
    pub dir: PathBuf,
    /// `file:line:column` of the `<include>` that brought it in, if one did.
    pub included_from: Option<String>,
    /// The search path of the whole load, shared by all its files.
    pub search: Rc<SearchPath>,
}

/// The folders relative file names are looked up in after the naming file's own folder:
/// the `<path>` folders, the last declared first, then the loaded scene's folder.
#[derive(Debug, Default)]
pub(crate) struct SearchPath {
    /// `<path>` folders, in declaration order.
    declared: RefCell<Vec<PathBuf>>,
    /// The folder of the scene file loaded (or of the text, for `load_str`).
    scene_dir: PathBuf,
}

impl SearchPath {
    /// A search path whose last resort is `scene_dir`.
    pub fn new(scene_dir: PathBuf) -> SearchPath {
        SearchPath {
            declared: RefCell::new(Vec::new()),
            scene_dir,
        }
    }

    /// Where the relative `name` is found, trying `own_dir` first; `None` when nowhere.
    pub fn find(&self, own_dir: &Path, name: &Path) -> Option<PathBuf> {
        let declared = self.declared.borrow();
        std::iter::once(own_dir)
            .chain(declared.iter().rev().map(PathBuf::as_path))
            .chain(std::iter::once(self.scene_dir.as_path()))
            .map(|d| d.join(name))
            .find(|p| p.exists())
    }

    /// Declare a `<path>` folder.
    fn declare(&self, dir: PathBuf) {
        self.declared.borrow_mut().push(dir);
    }
}

/// An attribute with the position of its value.
#[derive(Debug)]
pub(crate) struct Attr {
    pub name: String,
    pub value: String,
    pub pos: Position,
}

/// An element after substitution and include expansion.
#[derive(Debug)]
pub(crate) struct Element {
    pub tag: String,
    pub attrs: Vec<Attr>,
    pub children: Vec<Element>,
    pub file: Rc<SourceFile>,
    pub pos: Position,
}

impl Element {
    /// An error at this element's start tag.
    pub fn error(&self, message: impl Into<String>) -> SceneFileError {
        self.noted(SceneFileError::at(&self.file.name, self.pos, message))
    }

    fn noted(&self, e: SceneFileError) -> SceneFileError {
        match &self.file.included_from {
            Some(from) => e.note(format!("included from {from}")),
            None => e,
        }
    }

    /// An error at an attribute's value.
    pub fn attr_error(&self, attr: &Attr, message: impl Into<String>) -> SceneFileError {
        self.noted(SceneFileError::at(&self.file.name, attr.pos, message))
    }

    pub fn attr(&self, name: &str) -> Option<&Attr> {
        self.attrs.iter().find(|a| a.name == name)
    }

    pub fn require(&self, name: &str) -> Result<&Attr, SceneFileError> {
        self.attr(name)
            .ok_or_else(|| self.error(format!("<{}> is missing the attribute '{name}'", self.tag)))
    }

    /// Every attribute must be one of `allowed`.
    pub fn check_attrs(&self, allowed: &[&str]) -> Result<(), SceneFileError> {
        for a in &self.attrs {
            if !allowed.contains(&a.name.as_str()) {
                return Err(self.attr_error(
                    a,
                    format!(
                        "unknown attribute '{}' on <{}>{}",
                        a.name,
                        self.tag,
                        crate::error::expected_names(&a.name, allowed)
                    ),
                ));
            }
        }
        Ok(())
    }

    /// Resolve a file name given in this element's file through the search path (see the
    /// module docs); a name found nowhere is joined to the file's folder, so the error
    /// that follows names the first place looked in.
    pub fn resolve(&self, path: &str) -> PathBuf {
        let p = Path::new(path);
        if p.is_absolute() {
            return p.to_path_buf();
        }
        self.file
            .search
            .find(&self.file.dir, p)
            .unwrap_or_else(|| self.file.dir.join(p))
    }
}

/// Reads scene documents, expanding includes and substituting parameters.
pub(crate) struct XmlReader {
    /// `-D name=value` and `<default>` values.
    params: HashMap<String, String>,
    /// Files being read, outermost first (for cycle detection).
    stack: Vec<PathBuf>,
    /// The command-line names, and which of them the files use.
    defined: Vec<String>,
    used: std::cell::RefCell<std::collections::HashSet<String>>,
    /// The scene files read so far: the one loaded, then its includes.
    pub inputs: Inputs,
    /// The load's search path, made when the first file is read.
    search: Option<Rc<SearchPath>>,
}

impl XmlReader {
    pub fn new(defines: &[(String, String)]) -> XmlReader {
        XmlReader {
            params: defines.iter().cloned().collect(),
            stack: Vec::new(),
            defined: defines.iter().map(|(n, _)| n.clone()).collect(),
            used: Default::default(),
            inputs: Inputs::default(),
            search: None,
        }
    }

    /// The load's search path; the first call fixes the scene folder to `dir`.
    pub fn search_path(&mut self, dir: &Path) -> Rc<SearchPath> {
        self.search
            .get_or_insert_with(|| Rc::new(SearchPath::new(dir.to_path_buf())))
            .clone()
    }

    /// Read the scene file at `path`; the root `<scene>` element.
    pub fn read_file(&mut self, path: &Path) -> Result<Element, SceneFileError> {
        self.read_included(path, None)
    }

    fn read_included(
        &mut self,
        path: &Path,
        included_from: Option<String>,
    ) -> Result<Element, SceneFileError> {
        let name = path.display().to_string();
        let bytes = self
            .inputs
            .read(path, |p| {
                weft_render::input::read_file(p, weft_render::input::MAX_SCENE_BYTES)
            })
            .map_err(|e| SceneFileError::file(&name, format!("the scene file {e}")))?;
        let text = String::from_utf8(bytes).map_err(|e| {
            SceneFileError::file(
                &name,
                format!(
                    "the scene file is not UTF-8 (invalid byte at offset {})",
                    e.utf8_error().valid_up_to()
                ),
            )
        })?;
        let canonical = path.canonicalize().unwrap_or_else(|_| path.to_path_buf());
        let dir = path.parent().map(Path::to_path_buf).unwrap_or_default();
        let search = self.search_path(&dir);
        self.stack.push(canonical);
        let result = self.read_text(
            &text,
            Rc::new(SourceFile {
                name,
                dir,
                included_from,
                search,
            }),
        );
        self.stack.pop();
        result
    }

    /// Read a scene document from text; `file` names it and gives its folder.
    pub fn read_text(
        &mut self,
        text: &str,
        file: Rc<SourceFile>,
    ) -> Result<Element, SceneFileError> {
        let options = roxmltree::ParsingOptions {
            allow_dtd: false,
            ..Default::default()
        };
        let doc = roxmltree::Document::parse_with_options(text, options).map_err(|e| {
            let p = e.pos();
            SceneFileError::at(
                &file.name,
                Position {
                    line: p.row as usize,
                    column: p.col as usize,
                },
                format!("invalid XML: {e}"),
            )
        })?;
        let root = doc.root_element();
        let positions = Positions::new(text);
        let pos_of = |offset: usize| positions.of(offset);
        let root_tag = root.tag_name().name();
        let included_object = file.included_from.is_some() && OBJECT_TAGS.contains(&root_tag);
        if root_tag != "scene" && !included_object {
            return Err(SceneFileError::at(
                &file.name,
                pos_of(root.range().start),
                format!(
                    "the root element is <{}>; expected <scene version=\"3.0.0\">",
                    root.tag_name().name()
                ),
            ));
        }
        // As in Mitsuba 3, where <scene> is an object: 'id' and 'name' are allowed too. An
        // included object's attributes (its 'type', say) are checked like any object's.
        if let Some(a) = root
            .attributes()
            .filter(|_| root_tag == "scene")
            .find(|a| !["version", "id", "name"].contains(&a.name()))
        {
            return Err(SceneFileError::at(
                &file.name,
                pos_of(a.range().start),
                format!(
                    "unknown attribute '{}' on <scene>; it takes 'version' (and 'id', 'name')",
                    a.name()
                ),
            ));
        }
        match root.attribute("version") {
            None => {
                return Err(SceneFileError::at(
                    &file.name,
                    pos_of(root.range().start),
                    "<scene> is missing the attribute 'version' (e.g. version=\"3.0.0\")",
                ));
            }
            Some(v) => {
                let major = v
                    .split('.')
                    .next()
                    .and_then(|m| m.trim().parse::<u32>().ok());
                if !matches!(major, Some(2 | 3)) {
                    let a = root.attribute_node("version").expect("present");
                    return Err(SceneFileError::at(
                        &file.name,
                        pos_of(a.range_value().start),
                        format!(
                            "unsupported scene version '{v}'; weft reads Mitsuba 3 scenes (version 3.x, or 2.x)"
                        ),
                    ));
                }
            }
        }
        // Defaults first: they apply to the whole document, wherever they are written.
        self.check_default_order(root, &file, &positions)?;
        for child in root.children().filter(|c| c.is_element()) {
            if child.tag_name().name() == "default" {
                let el = self.convert(child, &file, &positions, 1, false)?;
                el.check_attrs(&["name", "value"])?;
                let name = el.require("name")?.value.clone();
                let value = el.require("value")?.value.clone();
                if !is_identifier(&name) {
                    return Err(el.attr_error(
                        el.attr("name").expect("present"),
                        format!("parameter name '{name}' must be letters, digits and '_'"),
                    ));
                }
                self.params.entry(name).or_insert(value);
            }
        }
        let mut el = self.convert(root, &file, &positions, 0, true)?;
        if included_object {
            // The version belongs to the file, not to the object at its root.
            el.attrs.retain(|a| a.name != "version");
        }
        Ok(el)
    }

    fn convert(
        &mut self,
        node: roxmltree::Node<'_, '_>,
        file: &Rc<SourceFile>,
        text: &Positions<'_>,
        depth: usize,
        expand: bool,
    ) -> Result<Element, SceneFileError> {
        let pos = text.of(node.range().start);
        let tag = node.tag_name().name().to_owned();
        if depth > MAX_DEPTH {
            return Err(SceneFileError::at(
                &file.name,
                pos,
                format!("elements nest deeper than {MAX_DEPTH} levels"),
            ));
        }
        let mut attrs = Vec::new();
        for a in node.attributes() {
            let apos = text.of(a.range_value().start);
            let value = self.substitute(a.value(), &file.name, apos)?;
            attrs.push(Attr {
                name: a.name().to_owned(),
                value,
                pos: apos,
            });
        }
        let mut el = Element {
            tag,
            attrs,
            children: Vec::new(),
            file: file.clone(),
            pos,
        };
        for child in node.children() {
            if child.is_text() {
                let t = child.text().unwrap_or("");
                if !t.trim().is_empty() {
                    let off = child.range().start + (t.len() - t.trim_start().len());
                    return Err(SceneFileError::at(
                        &file.name,
                        text.of(off),
                        format!(
                            "unexpected text '{}' inside <{}>; values go in attributes",
                            t.trim(),
                            el.tag
                        ),
                    ));
                }
                continue;
            }
            if !child.is_element() {
                continue;
            }
            let name = child.tag_name().name();
            if name == "default" {
                if depth != 0 {
                    let c = self.convert(child, file, text, depth + 1, false)?;
                    return Err(c.error("<default> must be a direct child of <scene>"));
                }
                continue;
            }
            let c = self.convert(child, file, text, depth + 1, expand)?;
            if name == "include" && expand {
                // As in Mitsuba, an included <scene>'s children join the element that
                // includes it; a file whose root is an object becomes one child.
                let included = self.include(&c)?;
                if included.tag == "scene" {
                    el.children.extend(included.children);
                } else {
                    el.children.push(included);
                }
            } else if name == "path" && expand {
                if depth != 0 {
                    return Err(c.error("<path> must be a direct child of <scene>"));
                }
                self.declare_path(&c)?;
            } else {
                el.children.push(c);
            }
        }
        Ok(el)
    }

    /// Add a `<path>` folder to the search path: a relative one is taken from the
    /// declaring file's folder, else looked up on the search path, as Mitsuba does.
    fn declare_path(&mut self, el: &Element) -> Result<(), SceneFileError> {
        el.check_attrs(&["value"])?;
        let attr = el.require("value")?;
        let dir = el.resolve(&attr.value);
        if !dir.is_dir() {
            return Err(el.attr_error(
                attr,
                format!(
                    "<path>: the folder {} does not exist (a relative path is taken from the folder of {}, then the search path)",
                    dir.display(),
                    el.file.name
                ),
            ));
        }
        el.file.search.declare(dir);
        Ok(())
    }

    fn include(&mut self, el: &Element) -> Result<Element, SceneFileError> {
        el.check_attrs(&["filename", "name"])?;
        let attr = el.require("filename")?;
        let path = el.resolve(&attr.value);
        if let Err(e) = weft_render::input::check_file(&path) {
            return Err(el.attr_error(
                attr,
                format!("the included scene file {} {e}", path.display()),
            ));
        }
        let canonical = path.canonicalize().unwrap_or_else(|_| path.clone());
        if let Some(i) = self.stack.iter().position(|p| *p == canonical) {
            let chain: Vec<String> = self.stack[i..]
                .iter()
                .chain(std::iter::once(&canonical))
                .map(|p| p.display().to_string())
                .collect();
            return Err(el.attr_error(attr, format!("cyclic include: {}", chain.join(" -> "))));
        }
        if self.stack.len() >= MAX_INCLUDE_DEPTH {
            return Err(el.attr_error(
                attr,
                format!("includes nest deeper than {MAX_INCLUDE_DEPTH} files"),
            ));
        }
        let from = format!("{}:{}", el.file.name, attr.pos);
        self.read_included(&path, Some(from.clone())).map_err(|e| {
            if e.message.contains("(included from") {
                e
            } else {
                e.note(format!("included from {from}"))
            }
        })
    }

    /// An error when a `<default>` value names a parameter that only a later `<default>`
    /// defines (or its own): as in Mitsuba 3, a default is substituted when it is read,
    /// with the `-D` values and the defaults above it, so the message says where the
    /// parameter is defined and to move it up, instead of calling it undefined.
    fn check_default_order(
        &self,
        root: roxmltree::Node<'_, '_>,
        file: &SourceFile,
        text: &Positions<'_>,
    ) -> Result<(), SceneFileError> {
        let defaults: Vec<(&str, roxmltree::Attribute<'_, '_>, usize)> = root
            .children()
            .filter(|c| c.has_tag_name("default"))
            .filter_map(|c| {
                let line = text.of(c.range().start).line;
                Some((c.attribute("name")?, c.attribute_node("value")?, line))
            })
            .collect();
        for (k, (name, value, _)) in defaults.iter().enumerate() {
            for used in param_names(value.value()) {
                let known = self.params.contains_key(used)
                    || defaults[..k].iter().any(|(n, _, _)| *n == used);
                if known {
                    continue;
                }
                let pos = text.of(value.range_value().start);
                let problem = if used == *name {
                    format!("<default name=\"{name}\"> uses '${used}', its own value")
                } else if let Some((_, _, line)) =
                    defaults[k + 1..].iter().find(|(n, _, _)| *n == used)
                {
                    format!(
                        "'${used}' is defined by the <default> at line {line}, below this one; a <default> can use only -D values and the defaults above it (as in Mitsuba 3): move <default name=\"{used}\"> up"
                    )
                } else {
                    continue; // undefined everywhere: the substitution says so
                };
                return Err(SceneFileError::at(&file.name, pos, problem));
            }
        }
        Ok(())
    }

    /// Replace every `$name` with its parameter value.
    fn substitute(&self, value: &str, file: &str, pos: Position) -> Result<String, SceneFileError> {
        if !value.contains('$') {
            return Ok(value.to_owned());
        }
        let mut out = String::new();
        let mut rest = value;
        while let Some(i) = rest.find('$') {
            out.push_str(&rest[..i]);
            let after = &rest[i + 1..];
            let len = after
                .find(|c: char| !(c.is_ascii_alphanumeric() || c == '_'))
                .unwrap_or(after.len());
            let name = &after[..len];
            if name.is_empty() {
                return Err(SceneFileError::at(
                    file,
                    pos,
                    format!("'$' in '{value}' is not followed by a parameter name"),
                ));
            }
            match self.params.get(name) {
                Some(v) => {
                    self.used.borrow_mut().insert(name.to_owned());
                    out.push_str(v)
                }
                None => {
                    let mut known: Vec<&str> = self.params.keys().map(String::as_str).collect();
                    known.sort_unstable();
                    return Err(SceneFileError::at(
                        file,
                        pos,
                        format!(
                            "undefined parameter '${name}': give it with -D {name}=VALUE or <default name=\"{name}\" value=\"...\"/>{}",
                            if known.is_empty() {
                                String::new()
                            } else {
                                crate::error::expected_names(name, &known)
                            }
                        ),
                    ));
                }
            }
            rest = &after[len..];
        }
        out.push_str(rest);
        Ok(out)
    }
}

impl XmlReader {
    /// Command-line parameters that no `$name` and no `<default>` of the files refers to.
    pub fn unused_defines(&self) -> Vec<String> {
        let used = self.used.borrow();
        self.defined
            .iter()
            .filter(|n| !used.contains(*n))
            .cloned()
            .collect()
    }
}

fn is_identifier(s: &str) -> bool {
    !s.is_empty() && s.chars().all(|c| c.is_ascii_alphanumeric() || c == '_')
}

/// The parameter names `$name` in `value`.
fn param_names(value: &str) -> impl Iterator<Item = &str> {
    value.split('$').skip(1).map(|after| {
        let len = after
            .find(|c: char| !(c.is_ascii_alphanumeric() || c == '_'))
            .unwrap_or(after.len());
        &after[..len]
    })
}
