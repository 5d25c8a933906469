//! Reading Mitsuba 3 XML elements across the scene's files: `file:line`
//! errors, `$name` substitution ([`super::document`]), `<include>`d
//! children spliced in place, `<ref id=...>` resolved wherever an element
//! may stand (and `<alias>`), property names of scenes older than version
//! 2 read in their camelCase spelling, typed properties (`float`,
//! `integer`, `boolean`, `string`, `rgb`, `spectrum`, `point`, `vector`)
//! and `to_world` transforms (`translate`, `rotate`, `scale`, `matrix`,
//! `lookat`, composed in file order as Mitsuba does: each step is applied
//! after the ones before it).

use super::MitsubaError;
use super::document::{Params, Resolver, Source, substitute};
use crate::geom::Vec3;
use crate::material::{Rgb, SampledSpectrum};
use glam::{DMat4, DVec4};
use roxmltree::{Document, Node};
use std::cell::RefCell;
use std::collections::HashMap;
use std::path::{Path, PathBuf};

/// The scene's documents, their parameters, ids and file resolver.
pub(super) struct Reader<'a> {
    /// The scene file.
    pub file: &'a Path,
    sources: &'a [Source],
    docs: &'a [Document<'a>],
    pub defaults: Params,
    resolver: Resolver,
    /// Elements by `id` (and `<alias as=...>`).
    ids: HashMap<String, Node<'a, 'a>>,
    /// Per document: written for Mitsuba before version 2 (camelCase names).
    legacy: Vec<bool>,
    /// Warnings raised while reading properties (drained by the builder).
    notes: RefCell<Vec<String>>,
    /// Approximations are errors ([`super::MitsubaOptions::strict`]).
    strict: bool,
}

impl<'a> Reader<'a> {
    /// A reader of `docs` (parsed from `sources`, the scene file first);
    /// `strict`: what it would approximate is an error.
    pub fn new(
        sources: &'a [Source],
        docs: &'a [Document<'a>],
        defaults: Params,
        resolver: Resolver,
        strict: bool,
    ) -> Result<Reader<'a>, MitsubaError> {
        let legacy = docs.iter().map(|d| major_version(d.root_element()).is_some_and(|v| v < 2)).collect();
        let mut reader = Reader {
            file: &sources[0].file,
            sources,
            docs,
            defaults,
            resolver,
            ids: HashMap::new(),
            legacy,
            notes: RefCell::new(Vec::new()),
            strict,
        };
        reader.collect_ids()?;
        Ok(reader)
    }

    fn collect_ids(&mut self) -> Result<(), MitsubaError> {
        let mut ids: HashMap<String, Node<'a, 'a>> = HashMap::new();
        let mut aliases = Vec::new();
        for doc in self.docs {
            for node in doc.root_element().descendants().filter(Node::is_element).skip(1) {
                if node.has_tag_name("alias") {
                    aliases.push(node);
                    continue;
                }
                if node.has_tag_name("ref") {
                    continue;
                }
                let Some(id) = self.attr(node, "id")? else { continue };
                if let Some(first) = ids.insert(id.clone(), node) {
                    let message = format!("id {id:?} is defined twice (first at {})", self.place(first));
                    return Err(self.error(node, message));
                }
            }
        }
        for a in aliases {
            let (id, alias) = (self.need(a, "id")?, self.need(a, "as")?);
            let target =
                *ids.get(&id).ok_or_else(|| self.error(a, format!("<alias>: no element has id {id:?}")))?;
            ids.insert(alias, target);
        }
        self.ids = ids;
        Ok(())
    }

    /// The index of the document `node` is in.
    pub fn doc_of(&self, node: Node) -> usize {
        let doc = node.document() as *const Document as *const u8;
        self.docs.iter().position(|d| std::ptr::eq(d as *const Document as *const u8, doc)).unwrap_or(0)
    }

    /// The file `node` is in.
    pub fn file_of(&self, node: Node) -> &'a Path {
        &self.sources[self.doc_of(node)].file
    }

    /// The 1-based line where `node` starts.
    pub fn line(&self, node: Node) -> usize {
        node.document().text_pos_at(node.range().start).row as usize
    }

    /// Records a warning at `node` that something is approximated; an
    /// error when strict.
    pub fn approximate(&self, node: Node, message: impl std::fmt::Display) -> Result<(), MitsubaError> {
        if self.strict {
            return Err(self.error(node, format!("{message} (refused by --strict)")));
        }
        let place = self.place(node);
        self.notes.borrow_mut().push(format!("{place}: {message}"));
        Ok(())
    }

    /// The warnings recorded so far.
    pub fn take_notes(&self) -> Vec<String> {
        self.notes.take()
    }

    /// `file:line` of `node`, for warnings.
    pub fn place(&self, node: Node) -> String {
        format!("{}:{}", self.file_of(node).display(), self.line(node))
    }

    /// An error at `node`.
    pub fn error(&self, node: Node, message: impl Into<String>) -> MitsubaError {
        MitsubaError::Invalid {
            file: self.file_of(node).into(),
            line: self.line(node),
            message: message.into(),
        }
    }

    /// Attribute `name` of `node` with `$var`s substituted.
    pub fn attr(&self, node: Node, name: &str) -> Result<Option<String>, MitsubaError> {
        let Some(v) = node.attribute(name) else { return Ok(None) };
        substitute(v, &self.defaults).map(Some).map_err(|n| {
            self.error(
                node,
                format!("${n} is not defined (add <default name=\"{n}\" value=...> or -D {n}=...)"),
            )
        })
    }

    /// Attribute `name`, which must be present.
    pub fn need(&self, node: Node, name: &str) -> Result<String, MitsubaError> {
        self.attr(node, name)?.ok_or_else(|| {
            self.error(node, format!("<{}> needs the attribute `{name}`", node.tag_name().name()))
        })
    }

    /// The element children of `node`, each `<include>` replaced by the
    /// included file's elements; `<ref>`s stay (see [`Reader::resolve`]).
    pub fn elements<'n>(&self, node: Node<'n, 'n>) -> Vec<Node<'n, 'n>>
    where
        'a: 'n,
    {
        let mut out = Vec::new();
        for c in node.children().filter(Node::is_element) {
            match c.has_tag_name("include").then(|| self.included_root(c)).flatten() {
                Some(root) if root.has_tag_name("scene") => out.extend(self.elements(root)),
                Some(root) => out.push(root),
                None => out.push(c),
            }
        }
        out
    }

    /// The root element of the file an `<include>` names (read by
    /// [`super::document::read_sources`]).
    fn included_root<'n>(&self, include: Node<'n, 'n>) -> Option<Node<'n, 'n>>
    where
        'a: 'n,
    {
        let name = self.attr(include, "filename").ok()??;
        let target = self.resolver.resolve(self.file_of(include), &name).ok()?;
        let k = self.sources.iter().position(|s| s.file == target)?;
        Some(self.docs[k].root_element())
    }

    /// The element a `<ref id=...>` names (any other node is itself).
    pub fn resolve<'n>(&self, node: Node<'n, 'n>) -> Result<Node<'n, 'n>, MitsubaError>
    where
        'a: 'n,
    {
        if !node.has_tag_name("ref") {
            return Ok(node);
        }
        let id = self.need(node, "id")?;
        self.ids
            .get(&id)
            .copied()
            .ok_or_else(|| self.error(node, format!("<ref id={id:?}>: no element has this id")))
    }

    /// The element children of `node` with `<ref>`s resolved.
    pub fn resolved<'n>(&self, node: Node<'n, 'n>) -> Result<Vec<Node<'n, 'n>>, MitsubaError>
    where
        'a: 'n,
    {
        self.elements(node).into_iter().map(|c| self.resolve(c)).collect()
    }

    /// The first child element of `node` with tag `tag` (after includes
    /// and references).
    pub fn child<'n>(&self, node: Node<'n, 'n>, tag: &str) -> Result<Option<Node<'n, 'n>>, MitsubaError>
    where
        'a: 'n,
    {
        Ok(self.resolved(node)?.into_iter().find(|c| c.has_tag_name(tag)))
    }

    /// A file name written in `node`, looked for as Mitsuba does (and
    /// refused outside the sandbox).
    pub fn resolve_path(&self, node: Node, name: &str) -> Result<PathBuf, MitsubaError> {
        self.resolver
            .resolve(self.file_of(node), name)
            .map_err(|e| self.error(node, format!("file {name:?}: {e}")))
    }

    /// The child element of `node` with attribute `name="..."` (a
    /// `<ref name=...>` resolved to its element); camelCase names match
    /// in files older than version 2 (`toWorld` is `to_world`). A `<ref>`
    /// to an id no element has is an error naming its line.
    pub fn prop<'n>(&self, node: Node<'n, 'n>, name: &str) -> Result<Option<Node<'n, 'n>>, MitsubaError>
    where
        'a: 'n,
    {
        let legacy = self.legacy[self.doc_of(node)];
        let matches = |c: &Node| {
            c.attribute("name").is_some_and(|n| {
                n == name || (legacy && (snake_case(n) == name || legacy_alias(node, n, name)))
            })
        };
        let Some(found) = self.elements(node).into_iter().find(matches) else { return Ok(None) };
        self.resolve(found).map(Some)
    }

    /// Numbers separated by commas and/or spaces.
    pub fn numbers(&self, node: Node, text: &str) -> Result<Vec<f64>, MitsubaError> {
        text.split(|c: char| c == ',' || c.is_whitespace())
            .filter(|s| !s.is_empty())
            .map(|s| s.parse::<f64>().map_err(|_| self.error(node, format!("{s:?} is not a number"))))
            .collect()
    }

    fn number(&self, node: Node) -> Result<f64, MitsubaError> {
        let v = self.need(node, "value")?;
        match self.numbers(node, &v)?.as_slice() {
            [x] => Ok(*x),
            _ => Err(self.error(node, format!("expected one number, got {v:?}"))),
        }
    }

    /// A `<float>` or `<integer>` property.
    pub fn float<'n>(&self, node: Node<'n, 'n>, name: &str) -> Result<Option<f64>, MitsubaError>
    where
        'a: 'n,
    {
        match self.prop(node, name)? {
            Some(p) if p.has_tag_name("texture") => Ok(Some(self.texture_mean(p, name)?.average())),
            p => p.map(|p| self.number(p)).transpose(),
        }
    }

    /// A non-negative `<integer>` property.
    pub fn count<'n>(&self, node: Node<'n, 'n>, name: &str) -> Result<Option<u32>, MitsubaError>
    where
        'a: 'n,
    {
        let Some(p) = self.prop(node, name)? else { return Ok(None) };
        let v = self.number(p)?;
        if v >= 0.0 && v.fract() == 0.0 && v <= u32::MAX as f64 {
            Ok(Some(v as u32))
        } else {
            Err(self.error(p, format!("`{name}` must be a non-negative integer, got {v}")))
        }
    }

    pub fn string<'n>(&self, node: Node<'n, 'n>, name: &str) -> Result<Option<String>, MitsubaError>
    where
        'a: 'n,
    {
        self.prop(node, name)?.map(|p| self.need(p, "value")).transpose()
    }

    pub fn boolean<'n>(&self, node: Node<'n, 'n>, name: &str) -> Result<bool, MitsubaError>
    where
        'a: 'n,
    {
        self.boolean_or(node, name, false)
    }

    /// A `<boolean>` property, `default` when absent.
    pub fn boolean_or<'n>(&self, node: Node<'n, 'n>, name: &str, default: bool) -> Result<bool, MitsubaError>
    where
        'a: 'n,
    {
        match self.string(node, name)?.as_deref() {
            None => Ok(default),
            Some("false") => Ok(false),
            Some("true") => Ok(true),
            Some(v) => Err(self.error(node, format!("`{name}` must be true or false, got {v:?}"))),
        }
    }

    /// A colour property: `<rgb>`, `<spectrum>` (one value, or
    /// `wavelength:value` pairs converted to linear sRGB) or `<float>`.
    pub fn color<'n>(&self, node: Node<'n, 'n>, name: &str) -> Result<Option<Rgb>, MitsubaError>
    where
        'a: 'n,
    {
        let Some(p) = self.prop(node, name)? else { return Ok(None) };
        let value = self.attr(p, "value")?;
        match (p.tag_name().name(), value) {
            ("rgb", Some(v)) => match self.numbers(p, &v)?.as_slice() {
                [r, g, b] => Ok(Some(Rgb::new(*r, *g, *b))),
                [x] => Ok(Some(Rgb::splat(*x))),
                _ => Err(self.error(p, format!("<rgb> needs 3 numbers, got {v:?}"))),
            },
            ("float", Some(_)) => Ok(Some(Rgb::splat(self.number(p)?))),
            ("spectrum", Some(v)) if v.contains(':') => self.spectrum(p, &v).map(Some),
            ("spectrum", Some(_)) => Ok(Some(Rgb::splat(self.number(p)?))),
            ("texture", _) => self.texture_mean(p, name).map(Some),
            (tag, _) => Err(self.error(
                p,
                format!(
                    "`{name}`: <{tag}> is not supported here (give <rgb>, <spectrum>, <float> or <texture>)"
                ),
            )),
        }
    }

    /// The uniform value that stands in for the texture `node` given for
    /// the property `name`, with a warning: a checkerboard's mean colour
    /// (Mitsuba's defaults 0.4 and 0.2), 0.5 for any other plugin.
    fn texture_mean<'n>(&self, node: Node<'n, 'n>, name: &str) -> Result<Rgb, MitsubaError>
    where
        'a: 'n,
    {
        let kind = self.attr(node, "type")?.unwrap_or_default();
        let (mean, what) = match kind.as_str() {
            "checkerboard" => {
                let c0 = self.color(node, "color0")?.unwrap_or(Rgb::splat(0.4));
                let c1 = self.color(node, "color1")?.unwrap_or(Rgb::splat(0.2));
                ((c0 + c1) * 0.5, "its mean")
            }
            _ => (Rgb::splat(0.5), "0.5 in its place"),
        };
        let [r, g, b] = mean.to_array();
        self.approximate(
            node,
            format!("texture {kind:?} for `{name}` is not mapped: uniform, {what} ({r}, {g}, {b})"),
        )?;
        Ok(mean)
    }

    fn spectrum(&self, node: Node, text: &str) -> Result<Rgb, MitsubaError> {
        let (mut w, mut v) = (Vec::new(), Vec::new());
        for pair in text.split(',').map(str::trim).filter(|s| !s.is_empty()) {
            let bad = || self.error(node, format!("{pair:?} is not a wavelength:value pair"));
            let (a, b) = pair.split_once(':').ok_or_else(bad)?;
            w.push(a.trim().parse::<f64>().map_err(|_| bad())?);
            v.push(b.trim().parse::<f64>().map_err(|_| bad())?);
        }
        let s = SampledSpectrum::new(w, v).map_err(|e| self.error(node, e.to_string()))?;
        Ok(s.to_linear_srgb())
    }

    /// Three numbers from attributes `x`, `y`, `z` (each defaulting to
    /// `default`) or from `value`.
    pub fn xyz(&self, node: Node, default: f64) -> Result<Vec3, MitsubaError> {
        if let Some(v) = self.attr(node, "value")? {
            return match self.numbers(node, &v)?.as_slice() {
                [x, y, z] => Ok(Vec3::new(*x, *y, *z)),
                [s] => Ok(Vec3::splat(*s)),
                _ => Err(self.error(node, format!("expected 3 numbers, got {v:?}"))),
            };
        }
        let mut out = [default; 3];
        for (k, axis) in ["x", "y", "z"].into_iter().enumerate() {
            if let Some(s) = self.attr(node, axis)? {
                out[k] = self.numbers(node, &s)?.first().copied().unwrap_or(default);
            }
        }
        Ok(Vec3::from_array(out))
    }

    /// A `<point>` or `<vector>` property.
    pub fn point<'n>(&self, node: Node<'n, 'n>, name: &str) -> Result<Option<Vec3>, MitsubaError>
    where
        'a: 'n,
    {
        self.prop(node, name)?.map(|p| self.xyz(p, 0.0)).transpose()
    }

    /// A 3-vector attribute such as lookat's `origin="0, 0, 3.9"`.
    fn vec_attr(&self, node: Node, name: &str) -> Result<Vec3, MitsubaError> {
        let v = self.need(node, name)?;
        match self.numbers(node, &v)?.as_slice() {
            [x, y, z] => Ok(Vec3::new(*x, *y, *z)),
            _ => Err(self.error(node, format!("`{name}` needs 3 numbers, got {v:?}"))),
        }
    }

    /// The `<transform name="name">` of `node` (identity when absent).
    pub fn transform<'n>(&self, node: Node<'n, 'n>, name: &str) -> Result<DMat4, MitsubaError>
    where
        'a: 'n,
    {
        let Some(t) = self.prop(node, name)? else { return Ok(DMat4::IDENTITY) };
        if t.tag_name().name() != "transform" {
            return Err(self.error(t, format!("`{name}` must be a <transform>")));
        }
        let mut m = DMat4::IDENTITY;
        for step in self.elements(t) {
            m = self.step(step)? * m;
        }
        if !m.is_finite() {
            return Err(self.error(t, "the transform is not finite"));
        }
        Ok(m)
    }

    fn step(&self, op: Node) -> Result<DMat4, MitsubaError> {
        match op.tag_name().name() {
            "translate" => Ok(DMat4::from_translation(self.xyz(op, 0.0)?)),
            "scale" => Ok(DMat4::from_scale(self.xyz(op, 1.0)?)),
            "rotate" => {
                let axis = self.xyz(op, 0.0)?;
                let angle: f64 = self.numbers(op, &self.need(op, "angle")?)?.first().copied().unwrap_or(0.0);
                let axis = axis.try_normalize().ok_or_else(|| self.error(op, "the rotation axis is zero"))?;
                Ok(DMat4::from_axis_angle(axis, angle.to_radians()))
            }
            "matrix" => {
                let v = self.numbers(op, &self.need(op, "value")?)?;
                match v.len() {
                    16 => Ok(DMat4::from_cols_slice(&v).transpose()),
                    9 => Ok(DMat4::from_mat3(glam::DMat3::from_cols_slice(&v).transpose())),
                    n => Err(self.error(op, format!("<matrix> needs 16 (or 9) numbers, got {n}"))),
                }
            }
            "lookat" => self.lookat(op),
            other => Err(self.error(
                op,
                format!(
                    "unsupported transform <{other}> (supported: translate, rotate, scale, matrix, lookat)"
                ),
            )),
        }
    }

    /// Mitsuba's look-at frame: columns (left, up, forward, origin) with
    /// left = up x forward, so the camera looks along its local +z.
    fn lookat(&self, op: Node) -> Result<DMat4, MitsubaError> {
        let origin = self.vec_attr(op, "origin")?;
        let target = self.vec_attr(op, "target")?;
        let up = if op.attribute("up").is_some() { self.vec_attr(op, "up")? } else { Vec3::Y };
        let dir =
            (target - origin).try_normalize().ok_or_else(|| self.error(op, "lookat: target = origin"))?;
        let left = up
            .cross(dir)
            .try_normalize()
            .ok_or_else(|| self.error(op, "lookat: up is parallel to the view"))?;
        let new_up = dir.cross(left);
        Ok(DMat4::from_cols(
            left.extend(0.0),
            new_up.extend(0.0),
            dir.extend(0.0),
            DVec4::from((origin, 1.0)),
        ))
    }
}

/// The major version of a `<scene version="x.y.z">`.
fn major_version(root: Node) -> Option<u32> {
    root.attribute("version")?.split('.').next()?.trim().parse().ok()
}

/// Mitsuba's upgrade of pre-2.0 property names: an underscore before an
/// upper-case letter that follows a lower-case one, the run lower-cased
/// (`toWorld` -> `to_world`, `sampleCount` -> `sample_count`).
fn snake_case(name: &str) -> String {
    let mut out = String::with_capacity(name.len() + 4);
    let mut prev_lower = false;
    let mut in_run = false;
    for c in name.chars() {
        if c.is_ascii_uppercase() && (prev_lower || in_run) {
            if prev_lower {
                out.push('_');
            }
            out.push(c.to_ascii_lowercase());
            in_run = true;
            prev_lower = false;
        } else {
            out.push(c);
            in_run = false;
            prev_lower = c.is_ascii_lowercase();
        }
    }
    out
}

/// Other renames of the pre-2.0 upgrade: a diffuse BSDF's
/// `diffuseReflectance` is its `reflectance`.
fn legacy_alias(node: Node, written: &str, asked: &str) -> bool {
    asked == "reflectance" && written == "diffuseReflectance" && node.attribute("type") == Some("diffuse")
}

#[cfg(test)]
mod tests {
    use super::snake_case;

    #[test]
    fn camel_case_names_upgrade_as_mitsuba_does() {
        for (old, new) in
            [("toWorld", "to_world"), ("sampleCount", "sample_count"), ("intIOR", "int_ior"), ("fov", "fov")]
        {
            assert_eq!(snake_case(old), new);
        }
    }
}
