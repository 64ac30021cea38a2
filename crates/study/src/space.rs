//! Search-space files (`optimize --space FILE`): a TOML of bounds per parameter, on top of the
//! robot's own space (or a named one), so a different search space is not a copy of a whole
//! robot description.
//!
//! ```toml
//! # The Nao's Table 9 with XM's hip and ankle pitch terms widened to ±0.4 rad.
//! base = "table9"        # optional: table1, table9; default: the robot's own space
//! Hc = [-0.4, 0.4]
//! Ps = [-0.4, 0.4]
//! ```

use anyhow::{Context, Result, bail};
use gait::SearchSpace;
use std::path::Path;

/// The search space of `path` over `robot_space` (the robot's own), named after the file.
pub fn load_space(path: &Path, robot_space: &SearchSpace) -> Result<SearchSpace> {
    let text = std::fs::read_to_string(path)
        .with_context(|| format!("cannot read search-space file {}", path.display()))?;
    parse_space(path, &text, robot_space)
}

/// Parses a search-space file's text (see the module docs); errors name the file and the field.
pub fn parse_space(path: &Path, text: &str, robot_space: &SearchSpace) -> Result<SearchSpace> {
    let file = path.display();
    let table: toml::Table = toml::from_str(text).map_err(|e| {
        let line = sim::toml_error_line(text, &e).map_or(String::new(), |l| format!(", line {l}"));
        anyhow::anyhow!("{file}{line}: {}", e.message())
    })?;
    let mut space = match table.get("base") {
        None => robot_space.clone(),
        Some(toml::Value::String(name)) => SearchSpace::named(name).ok_or_else(|| {
            anyhow::anyhow!("{file}: field 'base' = \"{name}\": expected table1 or table9")
        })?,
        Some(v) => bail!("{file}: field 'base' = {v}: expected a space's name (table1, table9)"),
    };
    for (key, value) in &table {
        if key == "base" {
            continue;
        }
        let pair = value
            .as_array()
            .filter(|a| a.len() == 2)
            .and_then(|a| Some([number(&a[0])?, number(&a[1])?]))
            .ok_or_else(|| {
                anyhow::anyhow!("{file}: field '{key}' = {value}: expected [lo, hi] (two numbers)")
            })?;
        space
            .set_bound(key, pair[0], pair[1])
            .map_err(|m| anyhow::anyhow!("{file}: field '{key}': {m}"))?;
    }
    space.name = path
        .file_stem()
        .map_or_else(|| "custom".into(), |s| s.to_string_lossy().into_owned());
    Ok(space)
}

fn number(v: &toml::Value) -> Option<f64> {
    v.as_float().or_else(|| v.as_integer().map(|i| i as f64))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_space_file_overrides_the_robots_bounds_it_names() {
        let t9 = SearchSpace::named("table9").unwrap();
        let s = parse_space(Path::new("wide.toml"), "Hc = [-0.4, 0.4]\n", &t9).unwrap();
        assert_eq!(s.name, "wide");
        assert_eq!(
            s.bounds[gait::Param::Hc as usize],
            gait::Bound { lo: -0.4, hi: 0.4 }
        );
        assert_eq!(
            s.bounds[gait::Param::Oh as usize],
            t9.bounds[gait::Param::Oh as usize]
        );
        let s = parse_space(
            Path::new("x.toml"),
            "base = \"table1\"\nT = [0.25, 0.7]",
            &t9,
        )
        .unwrap();
        let t1 = SearchSpace::named("table1").unwrap();
        assert_eq!(
            s.bounds[gait::Param::A as usize],
            t1.bounds[gait::Param::A as usize]
        );
        assert_eq!(
            s.bounds[gait::Param::T as usize],
            gait::Bound { lo: 0.25, hi: 0.7 }
        );
    }

    #[test]
    fn bad_space_files_name_file_and_field() {
        let t1 = SearchSpace::named("table1").unwrap();
        for (text, want) in [
            ("Q = [0, 1]", "'Q'"),
            ("T = [1, 0]", "'T'"),
            ("T = 0.5", "'T'"),
            ("base = \"table7\"", "'base'"),
            ("T = [0, ", "line"),
        ] {
            let e = parse_space(Path::new("s.toml"), text, &t1)
                .unwrap_err()
                .to_string();
            assert!(e.contains("s.toml") && e.contains(want), "{text}: {e}");
        }
    }
}
