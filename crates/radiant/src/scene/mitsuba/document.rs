//! The files of a Mitsuba scene: the scene file and every file it
//! `<include>`s, their `$name` parameters, and where relative file names
//! are looked for.
//!
//! As Mitsuba 3 does (its XML parser, `src/core/parser.cpp`): parameters
//! given on the command line (`-D name=value`) win over `<default
//! name=... value=...>`, the first default of a name wins over later ones;
//! `$name` in any attribute is replaced by the longest parameter name that
//! matches, `\$` stays a literal `$`, and an undefined `$name` is an error.
//! An `<include filename=...>` is replaced by the children of the
//! included file's `<scene>` (or by its root element when that is not a
//! scene); its name is looked for next to the including file, then in the
//! `<path value=...>` folders the scene declares (relative to the file
//! that declares them), then next to the scene file.

use super::MitsubaError;
use roxmltree::{Document, Node, ParsingOptions};
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

/// Deepest chain of includes followed (a guard against cycles).
const MAX_INCLUDE_DEPTH: usize = 16;

/// One XML file of the scene and its text.
pub(super) struct Source {
    pub file: PathBuf,
    pub text: String,
}

/// Parameters by name: command-line defines first, then defaults.
pub(super) type Params = BTreeMap<String, String>;

/// Parses `text` (DTDs allowed: some exporters write one).
pub(super) fn parse<'t>(text: &'t str, file: &Path) -> Result<Document<'t>, MitsubaError> {
    let options = ParsingOptions { allow_dtd: true, ..ParsingOptions::default() };
    Document::parse_with_options(text, options).map_err(|e| MitsubaError::Invalid {
        file: file.into(),
        line: e.pos().row as usize,
        message: format!("XML: {e}"),
    })
}

fn line_of(doc: &Document, node: Node) -> usize {
    doc.text_pos_at(node.range().start).row as usize
}

/// Adds the `<default>`s among the root's children to `params` (a name
/// already there keeps its value).
pub(super) fn add_defaults(doc: &Document, file: &Path, params: &mut Params) -> Result<(), MitsubaError> {
    for d in doc.root_element().children().filter(|c| c.has_tag_name("default")) {
        let at =
            |m: &str| MitsubaError::Invalid { file: file.into(), line: line_of(doc, d), message: m.into() };
        let name =
            d.attribute("name").filter(|n| !n.is_empty()).ok_or_else(|| at("<default> needs a `name`"))?;
        let value = d.attribute("value").ok_or_else(|| at("<default> needs a `value`"))?;
        params.entry(name.to_owned()).or_insert_with(|| value.to_owned());
    }
    Ok(())
}

/// `value` with every `$name` replaced (see the module docs); Err names
/// the undefined parameter.
pub(super) fn substitute(value: &str, params: &Params) -> Result<String, String> {
    if !value.contains('$') {
        return Ok(value.to_owned());
    }
    let mut out = String::with_capacity(value.len());
    let mut rest = value;
    while let Some(k) = rest.find('$') {
        if rest[..k].ends_with('\\') {
            out.push_str(&rest[..k - 1]);
            out.push('$');
            rest = &rest[k + 1..];
            continue;
        }
        out.push_str(&rest[..k]);
        let after = &rest[k + 1..];
        let longest =
            params.iter().filter(|(name, _)| after.starts_with(name.as_str())).max_by_key(|(n, _)| n.len());
        match longest {
            Some((name, v)) => {
                out.push_str(v);
                rest = &after[name.len()..];
            }
            None => {
                let end =
                    after.find(|c: char| !(c.is_ascii_alphanumeric() || c == '_')).unwrap_or(after.len());
                return Err(after[..end].to_owned());
            }
        }
    }
    out.push_str(rest);
    Ok(out)
}

/// Where relative file names are looked for.
#[derive(Clone, Debug, Default)]
pub(super) struct Resolver {
    /// `<path>` folders, in the order declared.
    folders: Vec<PathBuf>,
    scene_dir: PathBuf,
    /// The caller's search path (`-a DIR`), looked in last.
    search_paths: Vec<PathBuf>,
}

impl Resolver {
    /// The file `name` names, seen from a node of `file`; the first
    /// candidate when none exists (so the error names it). An error when
    /// it lies outside the sandbox ([`crate::io::input::resolve`]).
    pub(super) fn resolve(&self, file: &Path, name: &str) -> std::io::Result<PathBuf> {
        let path = Path::new(name);
        if path.is_absolute() {
            return crate::io::input::resolve(Path::new(""), path);
        }
        let here = file.parent().unwrap_or(Path::new(".")).join(path);
        let others =
            self.folders.iter().chain([&self.scene_dir]).chain(&self.search_paths).map(|d| d.join(path));
        let found = std::iter::once(here.clone()).chain(others).find(|p| p.exists()).unwrap_or(here);
        crate::io::input::resolve(Path::new(""), &found)
    }
}

/// The scene file (`path`, its `text`) and, recursively, every file it
/// includes; the scene file comes first. Fills `params` with the files' defaults and
/// returns the resolver of the scene's `<path>`s and then `search_paths`.
pub(super) fn read_sources(
    path: &Path,
    text: String,
    params: &mut Params,
    search_paths: &[PathBuf],
) -> Result<(Vec<Source>, Resolver), MitsubaError> {
    let scene_dir = path.parent().unwrap_or(Path::new(".")).to_path_buf();
    let mut resolver = Resolver { folders: Vec::new(), scene_dir, search_paths: search_paths.to_vec() };
    {
        let doc = parse(&text, path)?;
        add_defaults(&doc, path, params)?;
        resolver.folders = path_folders(&doc, path, params)?;
    }
    let mut sources = vec![Source { file: path.into(), text }];
    let mut chain = vec![path.to_path_buf()];
    includes(0, &mut sources, &mut chain, params, &resolver)?;
    Ok((sources, resolver))
}

/// The `<path value=...>` folders among the root's children.
fn path_folders(doc: &Document, file: &Path, params: &Params) -> Result<Vec<PathBuf>, MitsubaError> {
    let dir = file.parent().unwrap_or(Path::new("."));
    let mut out = Vec::new();
    for p in doc.root_element().children().filter(|c| c.has_tag_name("path")) {
        let at = |m: String| MitsubaError::Invalid { file: file.into(), line: line_of(doc, p), message: m };
        let value = p.attribute("value").ok_or_else(|| at("<path> needs a `value`".into()))?;
        let value = substitute(value, params).map_err(|n| at(format!("${n} is not defined")))?;
        let folder = dir.join(value);
        if !folder.is_dir() {
            return Err(at(format!("<path>: the folder {} does not exist", folder.display())));
        }
        out.push(folder);
    }
    Ok(out)
}

/// Reads the files that `sources[index]` includes, and theirs.
fn includes(
    index: usize,
    sources: &mut Vec<Source>,
    chain: &mut Vec<PathBuf>,
    params: &mut Params,
    resolver: &Resolver,
) -> Result<(), MitsubaError> {
    let file = sources[index].file.clone();
    let mut found = Vec::new();
    {
        let doc = parse(&sources[index].text, &file)?;
        for inc in doc.descendants().filter(|n| n.has_tag_name("include")) {
            let at = |m: String| MitsubaError::Invalid {
                file: file.clone(),
                line: line_of(&doc, inc),
                message: m,
            };
            let name = inc.attribute("filename").ok_or_else(|| at("<include> needs a `filename`".into()))?;
            let name = substitute(name, params).map_err(|n| at(format!("${n} is not defined")))?;
            let target = resolver.resolve(&file, &name).map_err(|e| at(format!("<include> {name}: {e}")))?;
            if chain.len() >= MAX_INCLUDE_DEPTH || chain.contains(&target) {
                return Err(at(format!("<include> {name}: includes nest too deep or form a cycle")));
            }
            let text = crate::io::input::read_to_string(&target)
                .map_err(|e| at(format!("<include>: cannot read {}: {e}", target.display())))?;
            found.push((target, text));
        }
    }
    for (target, text) in found {
        if sources.iter().any(|s| s.file == target) {
            continue;
        }
        add_defaults(&parse(&text, &target)?, &target, params)?;
        sources.push(Source { file: target.clone(), text });
        chain.push(target);
        includes(sources.len() - 1, sources, chain, params, resolver)?;
        chain.pop();
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn substitution_takes_the_longest_name_and_keeps_escapes() {
        let params: Params =
            [("a", "1"), ("ab", "2"), ("spp", "64")].map(|(k, v)| (k.into(), v.into())).into();
        assert_eq!(substitute("$ab$a-$spp", &params).as_deref(), Ok("21-64"));
        assert_eq!(substitute("cost \\$5", &params).as_deref(), Ok("cost $5"));
        assert_eq!(substitute("$missing.", &params), Err("missing".into()));
        assert_eq!(substitute("plain", &params).as_deref(), Ok("plain"));
    }
}
