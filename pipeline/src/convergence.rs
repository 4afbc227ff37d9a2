//! The case files of a convergence study (docs/convergence.md): a case's variants, each with
//! its mesh refined (`[mesh] refinement`) or its time step divided, and the plan that lists
//! them for the stages and the table.

use serde::{Deserialize, Serialize};
use std::path::Path;

/// One variant of the case: its name (the file stem, so the stages' folder) and its levels.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Variant {
    pub name: String,
    /// 0 the case's own mesh; level L is refined by `mesh_ratio`^L.
    pub mesh_level: u32,
    /// 0 the case's own Δt; level L divides it by `time_ratio`^L.
    pub time_level: u32,
}

/// What `convergence plan` wrote and `convergence table` reads: `plan.json` in the study's
/// folder.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Plan {
    /// The case's name and file.
    pub case: String,
    pub case_file: String,
    pub mesh_ratio: f64,
    pub time_ratio: u32,
    /// The simulations run on every variant, each after the one it starts from.
    pub simulations: Vec<String>,
    pub variants: Vec<Variant>,
}

impl Plan {
    /// The three variants of the mesh study (`mesh`: the case's Δt, meshes 0, 1, 2) or of the
    /// time study (`time`: the case's mesh, Δt levels 0, 1, 2), coarse to fine.
    pub fn levels(&self, study: &str) -> Vec<&Variant> {
        let mut v: Vec<&Variant> = self
            .variants
            .iter()
            .filter(|v| match study {
                "mesh" => v.time_level == 0,
                _ => v.mesh_level == 0,
            })
            .collect();
        v.sort_by_key(|v| (v.mesh_level, v.time_level));
        v
    }

    /// The name of the variant at these levels.
    pub fn variant_name(case: &str, mesh_level: u32, time_level: u32) -> String {
        format!("{case}-m{mesh_level}-t{time_level}")
    }
}

/// The case file `text` (from the folder `case_file_dir`) as a variant: `[mesh] refinement`
/// set to `refinement`; every transient simulation's Δt divided by `divisor`, its output and
/// checkpoint intervals multiplied by it (the same instants are written); waveform paths made
/// absolute, so the variant reads the case's files from wherever it is written.
pub fn variant_text(
    text: &str,
    case_file_dir: &Path,
    refinement: f64,
    divisor: u32,
) -> Result<String, String> {
    let mut doc: toml::Table = toml::from_str(text).map_err(|e| e.to_string())?;
    let mesh = doc
        .entry("mesh")
        .or_insert_with(|| toml::Value::Table(toml::Table::new()));
    let toml::Value::Table(mesh) = mesh else {
        return Err("[mesh] is not a table".into());
    };
    mesh.insert("refinement".into(), toml::Value::Float(refinement));
    if let Some(toml::Value::Table(sims)) = doc.get_mut("simulation") {
        for (name, sim) in sims.iter_mut() {
            let toml::Value::Table(sim) = sim else {
                return Err(format!("simulation.{name} is not a table"));
            };
            if let Some(toml::Value::Table(time)) = sim.get_mut("time") {
                let dt = time
                    .get("dt")
                    .and_then(number)
                    .ok_or(format!("simulation.{name}.time.dt: expected a number"))?;
                time.insert("dt".into(), toml::Value::Float(dt / divisor as f64));
                let output = sim
                    .entry("output")
                    .or_insert_with(|| toml::Value::Table(toml::Table::new()));
                if let toml::Value::Table(output) = output {
                    for (key, default) in [("every", 1), ("checkpoint_every", 50)] {
                        let n = output
                            .get(key)
                            .and_then(|v| v.as_integer())
                            .unwrap_or(default);
                        if n > 0 {
                            output.insert(key.into(), toml::Value::Integer(n * divisor as i64));
                        }
                    }
                }
            }
        }
    }
    absolute_waveforms(&mut doc, case_file_dir);
    toml::to_string(&doc).map_err(|e| e.to_string())
}

fn number(v: &toml::Value) -> Option<f64> {
    v.as_float().or(v.as_integer().map(|i| i as f64))
}

/// Every `waveform = "file"` below `table`, relative to `dir`, made absolute.
fn absolute_waveforms(table: &mut toml::Table, dir: &Path) {
    for (key, value) in table.iter_mut() {
        match value {
            toml::Value::String(s) if key == "waveform" && Path::new(s.as_str()).is_relative() => {
                let p = dir.join(&*s);
                *s = p.canonicalize().unwrap_or(p).display().to_string();
            }
            toml::Value::Table(t) => absolute_waveforms(t, dir),
            _ => {}
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::case::Case;

    /// The carotid case as the time study's level 2 and the mesh study's level 1: it parses,
    /// with Δt a quarter, outputs and checkpoints at the same instants, the refinement set,
    /// and the waveforms found from another folder.
    #[test]
    fn a_variant_refines_the_case_and_keeps_its_instants() {
        let cases = Path::new(env!("CARGO_MANIFEST_DIR")).join("../cases");
        let text = std::fs::read_to_string(cases.join("carotid.toml")).unwrap();
        let original = Case::parse(&text, &cases.join("carotid.toml"), "carotid").unwrap();
        let v = variant_text(&text, &cases, 1.3, 4).unwrap();
        let elsewhere = std::env::temp_dir().join("x/carotid-m1-t2.toml");
        let case = Case::parse(&v, &elsewhere, "carotid-m1-t2").unwrap();
        assert_eq!(case.mesh.refinement, Some(1.3));
        let (a, b) = (
            &original.simulation["pulsatile-rigid"],
            &case.simulation["pulsatile-rigid"],
        );
        let (ta, tb) = (a.time.unwrap(), b.time.unwrap());
        assert_eq!(tb.dt, ta.dt / 4.0);
        assert_eq!(tb.end, ta.end);
        assert_eq!(b.output.every, 4 * a.output.every);
        assert_eq!(b.output.checkpoint_every, 4 * a.output.checkpoint_every);
        assert_eq!(case.simulation["steady"].time, None);
        let period = b.period(Path::new("/nowhere")).unwrap();
        assert_eq!(period, a.period(&cases).unwrap());
    }
}
