//! The graph of nesting and `<ref>`s, checked before anything is built: a cycle (a bsdf
//! that refers to itself, directly or through others) is an error at the `<ref>` that
//! closes it, and so is a path of nested and referenced objects deeper than
//! [`MAX_OBJECT_DEPTH`]. The build recurses along these paths, so this check is what keeps
//! it off the end of the stack.
//!
//! The walk is iterative and visits each element once (a referenced object's depth is
//! remembered), so it is linear in the size of the file.

use std::collections::HashMap;

use super::{R, key};
use crate::xml::Element;

/// Deepest path of nested and referenced objects accepted, counted in elements from a
/// top-level one. Mitsuba scenes nest a handful of levels; a chain of `<ref>`s longer than
/// this is refused rather than built recursively.
pub const MAX_OBJECT_DEPTH: usize = 256;

/// Where the walk is in one element: its next child, and the deepest path below it so far.
struct Frame<'e> {
    el: &'e Element,
    next: usize,
    below: usize,
}

enum Seen {
    /// On the walk's current path.
    Open,
    /// Finished: the number of elements on the deepest path starting at it.
    Done(usize),
}

/// How an element names itself in a message: its id (if it has one) and where it is.
fn describe(e: &Element) -> String {
    let at = format!("({}:{})", e.file.name, e.pos.line);
    match e.attr("id") {
        Some(id) => format!("'{}' {at}", id.value),
        None => at,
    }
}

/// Refuse a cycle of references and a path of objects deeper than [`MAX_OBJECT_DEPTH`],
/// for every top-level element of `root`; `ids` resolves `<ref id>` (an unknown id is left
/// for the build to report).
pub(super) fn check(root: &Element, ids: &HashMap<String, &Element>) -> R<()> {
    let mut seen: HashMap<usize, Seen> = HashMap::new();
    let mut path: Vec<Frame<'_>> = Vec::new();
    for top in &root.children {
        if seen.contains_key(&key(top)) {
            continue;
        }
        seen.insert(key(top), Seen::Open);
        path.push(Frame {
            el: top,
            next: 0,
            below: 0,
        });
        while let Some(f) = path.last_mut() {
            let Some(c) = f.el.children.get(f.next) else {
                // Every child done: this element is finished.
                let (el, depth) = (f.el, f.below + 1);
                path.pop();
                seen.insert(key(el), Seen::Done(depth));
                if let Some(parent) = path.last_mut() {
                    parent.below = parent.below.max(depth);
                }
                continue;
            };
            f.next += 1;
            // A `<ref>` stands for its target; any other child for itself.
            let (target, via) = if c.tag == "ref" {
                let Some(t) = c.attr("id").and_then(|id| ids.get(&id.value)) else {
                    continue;
                };
                (*t, Some(c))
            } else {
                (c, None)
            };
            let at = via.unwrap_or(target);
            match seen.get(&key(target)) {
                Some(Seen::Open) => {
                    let start = path
                        .iter()
                        .position(|f| std::ptr::eq(f.el, target))
                        .unwrap_or(0);
                    let mut names: Vec<String> = path[start..]
                        .iter()
                        .filter(|f| f.el.attr("id").is_some())
                        .map(|f| describe(f.el))
                        .collect();
                    names.push(describe(target));
                    return Err(at.error(format!(
                        "this <ref> closes a cycle of references: {}",
                        names.join(" -> ")
                    )));
                }
                Some(Seen::Done(d)) => {
                    let d = *d;
                    if path.len() + d > MAX_OBJECT_DEPTH {
                        return Err(too_deep(at, &path));
                    }
                    let f = path.last_mut().expect("the walk is inside an element");
                    f.below = f.below.max(d);
                }
                None => {
                    if path.len() >= MAX_OBJECT_DEPTH {
                        return Err(too_deep(at, &path));
                    }
                    seen.insert(key(target), Seen::Open);
                    path.push(Frame {
                        el: target,
                        next: 0,
                        below: 0,
                    });
                }
            }
        }
    }
    Ok(())
}

/// The error for a path of objects deeper than the limit, at element `at` of it.
fn too_deep(at: &Element, path: &[Frame<'_>]) -> crate::error::SceneFileError {
    let top = path[0].el;
    at.error(format!(
        "objects nest deeper than {MAX_OBJECT_DEPTH} levels through <ref>s and nested \
         elements (the path starts at <{}> {})",
        top.tag,
        describe(top)
    ))
}
