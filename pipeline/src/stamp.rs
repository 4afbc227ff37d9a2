//! Stage skipping: a stage records, beside its outputs, a hash of everything its outputs were
//! made from, and the next run skips when that hash and the outputs are unchanged.
//!
//! What goes in: the stage's name and parameters, the parts of the case file it reads (as
//! parsed TOML, so comments and layout do not count), the bytes of every input file (a missing
//! file hashes as absent, so one appearing reruns the stage), and the bytes of the stage's own
//! executable, so rebuilt code reruns the stages it may change. Content, not modification
//! times: a `touch` or a fresh checkout does not rerun anything, an edit always does.
//!
//! The stamp (`<stage>.stamp`, JSON) lists each input's hash and each output's, so the log can
//! say which input changed, and an output deleted or edited by hand reruns the stage.

use serde::{Deserialize, Serialize};
use std::io::Read;
use std::path::{Path, PathBuf};
use xxhash_rust::xxh3::Xxh3;

/// Everything one run of a stage depends on, in the order it was added.
#[derive(Debug, Clone, Default)]
pub struct Inputs {
    stage: String,
    items: Vec<Item>,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
struct Item {
    label: String,
    hash: String,
}

fn case_doc(case_file: &Path) -> Result<toml::Table, String> {
    let text =
        std::fs::read_to_string(case_file).map_err(|e| format!("{}: {e}", case_file.display()))?;
    text.parse()
        .map_err(|e: toml::de::Error| format!("{}: {}", case_file.display(), e.message()))
}

/// What the stamp file holds.
#[derive(Debug, Clone, Serialize, Deserialize)]
struct Record {
    stage: String,
    digest: String,
    inputs: Vec<Item>,
    outputs: Vec<Item>,
}

/// Whether a stage must run, and why.
#[derive(Debug, Clone, PartialEq)]
pub enum Freshness {
    UpToDate,
    /// The reason, for the log: `no stamp`, `input geometry.brep changed`, `output mesh.vtu missing`.
    Stale(String),
}

const ABSENT: &str = "absent";

fn hex(h: u128) -> String {
    format!("{h:032x}")
}

/// The xxh3-128 hash of a file's bytes, or `absent`. Streamed: field files reach hundreds of MB.
fn file_hash(path: &Path) -> std::io::Result<String> {
    let mut file = match std::fs::File::open(path) {
        Ok(f) => f,
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Ok(ABSENT.into()),
        Err(e) => return Err(e),
    };
    let mut hasher = Xxh3::new();
    let mut buf = vec![0u8; 1 << 20];
    loop {
        let n = file.read(&mut buf)?;
        if n == 0 {
            break;
        }
        hasher.update(&buf[..n]);
    }
    Ok(hex(hasher.digest128()))
}

impl Inputs {
    pub fn new(stage: &str) -> Inputs {
        Inputs {
            stage: stage.into(),
            items: Vec::new(),
        }
    }

    pub fn stage(&self) -> &str {
        &self.stage
    }

    /// A parameter or a piece of configuration, by its text.
    pub fn value(mut self, label: &str, text: &str) -> Inputs {
        self.items.push(Item {
            label: label.into(),
            hash: hex(xxhash_rust::xxh3::xxh3_128(text.as_bytes())),
        });
        self
    }

    /// The tables `keys` (dotted: `geometry`, `simulation.steady`) of a case file, as parsed
    /// TOML re-serialised in key order: an edit elsewhere in the file, or to a comment, leaves
    /// this stage alone. A missing table hashes as absent.
    pub fn case_tables(mut self, case_file: &Path, keys: &[&str]) -> Result<Inputs, String> {
        let doc = case_doc(case_file)?;
        for key in keys {
            let mut value = Some(toml::Value::Table(doc.clone()));
            for part in key.split('.') {
                value = value.and_then(|v| v.get(part).cloned());
            }
            let text = match value {
                Some(v) => toml::to_string(&toml::Table::from_iter([(key.to_string(), v)]))
                    .map_err(|e| format!("{}: {key}: {e}", case_file.display()))?,
                None => ABSENT.into(),
            };
            self = self.value(&format!("case {key}"), &text);
        }
        Ok(self)
    }

    /// What one simulation of a case reads: every table but the other simulations. Editing
    /// `[simulation.steady]` reruns the steady solve only.
    pub fn case_simulation(self, case_file: &Path, name: &str) -> Result<Inputs, String> {
        let doc = case_doc(case_file)?;
        let simulation = format!("simulation.{name}");
        let mut keys: Vec<&str> = doc
            .keys()
            .map(String::as_str)
            .filter(|k| *k != "simulation")
            .collect();
        keys.push(&simulation);
        self.case_tables(case_file, &keys)
    }

    /// The whole case, every table (as parsed).
    pub fn case(self, case_file: &Path) -> Result<Inputs, String> {
        let doc = case_doc(case_file)?;
        let keys: Vec<&str> = doc.keys().map(String::as_str).collect();
        self.case_tables(case_file, &keys)
    }

    /// An input file's bytes (or its absence).
    pub fn file(mut self, path: &Path) -> Result<Inputs, String> {
        let hash = file_hash(path).map_err(|e| format!("{}: {e}", path.display()))?;
        self.items.push(Item {
            label: path.display().to_string(),
            hash,
        });
        Ok(self)
    }

    /// The running program's bytes: a rebuilt stage binary reruns its stage.
    pub fn executable(self) -> Result<Inputs, String> {
        let exe = std::env::current_exe().map_err(|e| format!("the stage's executable: {e}"))?;
        let mut s = self.file(&exe)?;
        if let Some(last) = s.items.last_mut() {
            // The path differs between worktrees and installs; only the bytes matter.
            last.label = "executable".into();
        }
        Ok(s)
    }

    /// One hash over the stage's name and every input.
    pub fn digest(&self) -> String {
        let mut h = Xxh3::new();
        h.update(self.stage.as_bytes());
        for item in &self.items {
            h.update(&[0]);
            h.update(item.label.as_bytes());
            h.update(&[0]);
            h.update(item.hash.as_bytes());
        }
        hex(h.digest128())
    }
}

/// Where the stamp of `stage` lives in its output folder.
pub fn stamp_path(dir: &Path, stage: &str) -> PathBuf {
    dir.join(format!("{stage}.stamp"))
}

/// Compare the inputs with the stamp in `dir`, and the outputs with the ones it recorded.
pub fn check(dir: &Path, inputs: &Inputs) -> Freshness {
    let path = stamp_path(dir, &inputs.stage);
    let Ok(text) = std::fs::read_to_string(&path) else {
        return Freshness::Stale("no stamp".into());
    };
    let Ok(record) = serde_json::from_str::<Record>(&text) else {
        return Freshness::Stale(format!("unreadable stamp {}", path.display()));
    };
    if record.digest != inputs.digest() {
        let changed = inputs
            .items
            .iter()
            .find(|item| !record.inputs.contains(item))
            .map(|item| format!("{} changed", item.label))
            .unwrap_or_else(|| "inputs changed".into());
        return Freshness::Stale(changed);
    }
    for out in &record.outputs {
        match file_hash(Path::new(&out.label)) {
            Ok(h) if h == out.hash => {}
            Ok(h) if h == ABSENT => return Freshness::Stale(format!("{} missing", out.label)),
            _ => return Freshness::Stale(format!("{} changed", out.label)),
        }
    }
    Freshness::UpToDate
}

/// Record, after a successful run, what the outputs were made from. Written last and
/// atomically: a run that fails leaves the old stamp, which no longer matches its inputs.
pub fn record(dir: &Path, inputs: &Inputs, outputs: &[PathBuf]) -> Result<(), String> {
    let outputs = outputs
        .iter()
        .map(|p| {
            Ok(Item {
                label: p.display().to_string(),
                hash: file_hash(p).map_err(|e| format!("{}: {e}", p.display()))?,
            })
        })
        .collect::<Result<Vec<_>, String>>()?;
    let record = Record {
        stage: inputs.stage.clone(),
        digest: inputs.digest(),
        inputs: inputs.items.clone(),
        outputs,
    };
    let path = stamp_path(dir, &inputs.stage);
    let text = serde_json::to_string_pretty(&record).expect("a stamp serialises");
    crate::atomic::write(&path, text.as_bytes()).map_err(|e| format!("{}: {e}", path.display()))
}

/// Check that the input `files` of `inputs` are the files stage `producer` wrote into `dir`:
/// each one's hash (taken when it was added to `inputs`) against the output of that name in
/// the producer's stamp. A file cut short, edited, or left by a producer that did not finish
/// is refused in one line before any program reads it; a missing one is left for the stage to
/// report, with what to run first.
pub fn verify_produced(
    inputs: &Inputs,
    dir: &Path,
    producer: &str,
    files: &[PathBuf],
) -> Result<(), String> {
    let stamp = stamp_path(dir, producer);
    let rerun = format!("rerun the {producer} stage");
    let record = std::fs::read_to_string(&stamp)
        .ok()
        .and_then(|text| serde_json::from_str::<Record>(&text).ok());
    for file in files {
        let label = file.display().to_string();
        let Some(item) = inputs.items.iter().find(|i| i.label == label) else {
            continue;
        };
        if item.hash == ABSENT {
            continue;
        }
        let Some(record) = &record else {
            return Err(format!(
                "{label}: no complete {producer} stage wrote it ({} is missing or unreadable); {rerun}",
                stamp.display()
            ));
        };
        let name = file.file_name();
        let produced = record
            .outputs
            .iter()
            .find(|o| Path::new(&o.label).file_name() == name);
        match produced {
            Some(o) if o.hash == item.hash => {}
            Some(_) => {
                return Err(format!(
                    "{label}: not the file the {producer} stage wrote (its contents differ from {}); {rerun}",
                    stamp.display()
                ))
            }
            None => {
                return Err(format!(
                    "{label}: not an output of the {producer} stage ({} does not list it); {rerun}",
                    stamp.display()
                ))
            }
        }
    }
    Ok(())
}

/// Remove the stamp before a run, so that a run interrupted after overwriting some outputs
/// is never taken as up to date.
pub fn clear(dir: &Path, stage: &str) {
    let _ = std::fs::remove_file(stamp_path(dir, stage));
}

#[cfg(test)]
mod tests {
    use super::*;

    fn temp(name: &str) -> PathBuf {
        let d = std::env::temp_dir().join(format!("stamp-{name}-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&d);
        std::fs::create_dir_all(&d).unwrap();
        d
    }

    #[test]
    fn unchanged_inputs_are_up_to_date_and_any_change_is_named() {
        let dir = temp("fresh");
        let input = dir.join("in.txt");
        let output = dir.join("out.txt");
        std::fs::write(&input, "a").unwrap();
        let inputs = || Inputs::new("s").value("p", "1").file(&input).unwrap();
        assert_eq!(check(&dir, &inputs()), Freshness::Stale("no stamp".into()));
        std::fs::write(&output, "o").unwrap();
        record(&dir, &inputs(), std::slice::from_ref(&output)).unwrap();
        assert_eq!(check(&dir, &inputs()), Freshness::UpToDate);
        std::fs::write(&input, "b").unwrap();
        let Freshness::Stale(why) = check(&dir, &inputs()) else {
            panic!("an edited input must rerun")
        };
        assert!(why.contains("in.txt"), "{why}");
        std::fs::write(&input, "a").unwrap();
        assert_eq!(check(&dir, &inputs()), Freshness::UpToDate);
        let changed = Inputs::new("s").value("p", "2").file(&input).unwrap();
        assert_eq!(check(&dir, &changed), Freshness::Stale("p changed".into()));
        std::fs::remove_file(&output).unwrap();
        assert!(matches!(check(&dir, &inputs()), Freshness::Stale(w) if w.contains("missing")));
        std::fs::remove_dir_all(dir).unwrap();
    }

    #[test]
    fn an_input_is_accepted_only_as_its_producer_wrote_it() {
        let dir = temp("produced");
        let (brep, other) = (dir.join("geometry.brep"), dir.join("other.txt"));
        std::fs::write(&brep, "a whole shape").unwrap();
        let inputs = || Inputs::new("mesh").file(&brep).unwrap();
        let files = [brep.clone()];
        let e = verify_produced(&inputs(), &dir, "geometry", &files).unwrap_err();
        assert!(e.contains("geometry.stamp is missing"), "{e}");
        record(&dir, &Inputs::new("geometry"), std::slice::from_ref(&brep)).unwrap();
        verify_produced(&inputs(), &dir, "geometry", &files).unwrap();
        std::fs::write(&brep, "a whole sh").unwrap();
        let e = verify_produced(&inputs(), &dir, "geometry", &files).unwrap_err();
        assert!(
            e.starts_with(&brep.display().to_string())
                && e.contains("not the file the geometry stage wrote"),
            "{e}"
        );
        std::fs::write(&other, "x").unwrap();
        let listed = Inputs::new("mesh").file(&other).unwrap();
        let e = verify_produced(&listed, &dir, "geometry", &[other]).unwrap_err();
        assert!(e.contains("does not list it"), "{e}");
        std::fs::remove_file(&brep).unwrap();
        verify_produced(&inputs(), &dir, "geometry", &files).unwrap();
        std::fs::remove_dir_all(dir).unwrap();
    }

    #[test]
    fn only_the_named_case_tables_count() {
        let dir = temp("case");
        let case = dir.join("c.toml");
        let text = "[geometry.tube]\ndiameter = 0.02\n\n[simulation.a]\nwall = \"rigid\"\n";
        std::fs::write(&case, text).unwrap();
        let geometry = || {
            Inputs::new("g")
                .case_tables(&case, &["geometry"])
                .unwrap()
                .digest()
        };
        let before = geometry();
        std::fs::write(
            &case,
            format!("# a comment\n{}", text.replace("rigid", "x")),
        )
        .unwrap();
        assert_eq!(geometry(), before, "comments and other tables do not count");
        std::fs::write(&case, text.replace("0.02", "0.03")).unwrap();
        assert_ne!(geometry(), before);
        let sim = |name: &str| {
            Inputs::new("s")
                .case_simulation(&case, name)
                .unwrap()
                .digest()
        };
        let (a, b) = (sim("a"), sim("b"));
        let edited = text.replace("0.02", "0.03").replace("rigid", "x");
        std::fs::write(&case, edited).unwrap();
        assert_ne!(sim("a"), a, "its own simulation counts");
        assert_eq!(sim("b"), b, "another simulation does not");
        std::fs::remove_dir_all(dir).unwrap();
    }
}
