//! Flags for reading scene and mesh files, shared by the commands that
//! read them through [`radiant::scene::load`] and
//! [`radiant::scene::load_mesh`].

use anyhow::Result;
use radiant::geom::NonPlanar;
use radiant::scene::LoadOptions;

#[derive(clap::Args, Clone, Debug, Default)]
pub struct SceneArgs {
    /// Sets a Mitsuba scene parameter `$NAME`, as `mitsuba -D NAME=VALUE`
    /// (wins over the scene's <default>; repeatable).
    #[arg(short = 'D', long = "define", value_name = "NAME=VALUE", value_parser = parse_define)]
    pub define: Vec<(String, String)>,
    /// Refuses a Mitsuba scene with plugins radiant cannot render (by
    /// default each is named in a warning and left out).
    #[arg(long)]
    pub strict: bool,
    /// Adds a folder to the search path of the files a Mitsuba scene
    /// names (textures, meshes, includes), looked in after the scene's own
    /// folders, as `mitsuba -a DIR` (repeatable).
    #[arg(short = 'a', long = "search-path", value_name = "DIR")]
    pub search_path: Vec<std::path::PathBuf>,
}

impl SceneArgs {
    /// The library's options (faces off their plane split, as rendering
    /// wants).
    pub fn options(&self) -> LoadOptions {
        LoadOptions {
            defines: self.define.clone(),
            strict: self.strict,
            non_planar: NonPlanar::Split,
            search_paths: self.search_path.clone(),
        }
    }
}

fn parse_define(text: &str) -> Result<(String, String), String> {
    match text.split_once('=') {
        Some((name, value)) if !name.is_empty() => Ok((name.to_owned(), value.to_owned())),
        _ => Err(format!("{text:?}: give NAME=VALUE")),
    }
}

/// Prints a loader's warnings on stderr (not with --quiet).
pub fn print_warnings(warnings: &[String], quiet: bool) {
    if !quiet {
        warnings.iter().for_each(|w| eprintln!("radiant: warning: {w}"));
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn defines_split_at_the_first_equals_sign() {
        assert_eq!(parse_define("spp=16"), Ok(("spp".into(), "16".into())));
        assert_eq!(parse_define("f=a=b"), Ok(("f".into(), "a=b".into())));
        assert!(parse_define("=1").is_err() && parse_define("spp").is_err());
    }
}
