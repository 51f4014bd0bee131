//! Field output for ParaView beyond the final `fields.vtu`: one VTU file per load step and a
//! `.pvd` collection that indexes them by load, so that ParaView's time slider steps
//! through the loading.
//!
//! Each step file holds the fields of [`crate::io::output::state_vtk`] (u, s, h, Ψ and the
//! degraded stress), written by [`crate::io::vtu`]; the collection is a few lines of plain XML
//! written here.

use crate::io::output::{OutputError, state_vtk, write_atomic};
use crate::solver::Staggered;
use std::fmt;
use std::path::{Path, PathBuf};
use std::str::FromStr;

/// Which fields a run writes (`--fields`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum FieldOutput {
    /// No VTU files (keeps large ensembles and galleries small).
    None,
    /// `fields.vtu`, the final state (the default).
    #[default]
    Final,
    /// `fields.vtu`, plus `steps/step-NNNN.vtu` for every load step and `steps.pvd`.
    Steps,
}

impl FieldOutput {
    /// Whether `fields.vtu` is written.
    pub fn writes_final(self) -> bool {
        self != FieldOutput::None
    }

    /// Whether the per-step series is written.
    pub fn writes_steps(self) -> bool {
        self == FieldOutput::Steps
    }
}

impl FromStr for FieldOutput {
    type Err = String;

    fn from_str(text: &str) -> Result<Self, Self::Err> {
        match text {
            "none" => Ok(FieldOutput::None),
            "final" => Ok(FieldOutput::Final),
            "steps" => Ok(FieldOutput::Steps),
            other => Err(format!(
                "`{other}` is not a field output: use none, final or steps"
            )),
        }
    }
}

impl fmt::Display for FieldOutput {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            FieldOutput::None => "none",
            FieldOutput::Final => "final",
            FieldOutput::Steps => "steps",
        })
    }
}

/// The folder of the step files, inside a run's output folder.
pub const STEPS_DIR: &str = "steps";
/// The collection file, inside a run's output folder.
pub const COLLECTION_FILE: &str = "steps.pvd";

/// One entry of the collection: the load that indexes it and the file, relative to the
/// collection.
#[derive(Debug, Clone, PartialEq)]
pub struct SeriesEntry {
    /// The traction L in N/m for a traction ramp; the prescribed displacement (D or D̄) in m
    /// for displacement loading.
    pub load: f64,
    /// The VTU file, relative to the run's output folder (`steps/step-0001.vtu`).
    pub file: String,
}

/// The per-step VTU files of a run, as they are written, and their collection.
#[derive(Debug)]
pub struct StepSeries {
    dir: PathBuf,
    entries: Vec<SeriesEntry>,
}

impl StepSeries {
    /// Starts a series in the run folder `dir`: creates `dir/steps` and removes the step files
    /// an earlier run left there, so that the folder holds one run's series only.
    pub fn create(dir: &Path) -> Result<StepSeries, OutputError> {
        let steps = dir.join(STEPS_DIR);
        let fail = |path: &Path, e: std::io::Error| OutputError::Write {
            path: path.to_path_buf(),
            message: e.to_string(),
        };
        std::fs::create_dir_all(&steps).map_err(|e| fail(&steps, e))?;
        for entry in std::fs::read_dir(&steps).map_err(|e| fail(&steps, e))? {
            let path = entry.map_err(|e| fail(&steps, e))?.path();
            let name = path.file_name().and_then(|n| n.to_str()).unwrap_or("");
            if name.starts_with("step-") && name.ends_with(".vtu") {
                std::fs::remove_file(&path).map_err(|e| fail(&path, e))?;
            }
        }
        Ok(StepSeries {
            dir: dir.to_path_buf(),
            entries: Vec::new(),
        })
    }

    /// Writes the solver's state after load step `index` (1-based) as
    /// `steps/step-NNNN.vtu`, indexed by `load` (the step's load factor, or the prescribed
    /// displacement of a displacement-loaded run).
    pub fn write_step(
        &mut self,
        index: usize,
        load: f64,
        solver: &Staggered,
    ) -> Result<(), OutputError> {
        let file = format!("{STEPS_DIR}/step-{index:04}.vtu");
        let path = self.dir.join(&file);
        let bytes = state_vtk(solver).map_err(|e| OutputError::Write {
            path: path.clone(),
            message: e.to_string(),
        })?;
        write_atomic(&path, &bytes)?;
        self.entries.push(SeriesEntry { load, file });
        Ok(())
    }

    /// The entries written so far.
    pub fn entries(&self) -> &[SeriesEntry] {
        &self.entries
    }

    /// Writes `steps.pvd`, the collection of every step written.
    pub fn write_collection(&self) -> Result<(), OutputError> {
        write_atomic(
            &self.dir.join(COLLECTION_FILE),
            collection_xml(&self.entries).as_bytes(),
        )
    }
}

/// The ParaView collection (PVD) of `entries`, each a `DataSet` with the load as its
/// `timestep`.
pub fn collection_xml(entries: &[SeriesEntry]) -> String {
    let mut xml = String::from(
        "<?xml version=\"1.0\"?>\n\
         <!-- floecrack load steps: timestep is the traction L (N/m) of a traction ramp, or the \
         prescribed displacement (m) of displacement loading -->\n\
         <VTKFile type=\"Collection\" version=\"0.1\" byte_order=\"LittleEndian\">\n  <Collection>\n",
    );
    for e in entries {
        xml.push_str(&format!(
            "    <DataSet timestep=\"{}\" group=\"\" part=\"0\" file=\"{}\"/>\n",
            e.load,
            crate::io::vtu::escape(&e.file)
        ));
    }
    xml.push_str("  </Collection>\n</VTKFile>\n");
    xml
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn field_output_parses_its_three_words_and_refuses_others() {
        for f in [FieldOutput::None, FieldOutput::Final, FieldOutput::Steps] {
            assert_eq!(f.to_string().parse::<FieldOutput>(), Ok(f));
        }
        let err = "all".parse::<FieldOutput>().unwrap_err();
        assert!(err.contains("`all`") && err.contains("none, final or steps"));
        assert_eq!(FieldOutput::default(), FieldOutput::Final);
    }

    #[test]
    fn collection_lists_every_entry_in_order_with_its_load() {
        let entries = vec![
            SeriesEntry {
                load: 5000.0,
                file: "steps/step-0001.vtu".into(),
            },
            SeriesEntry {
                load: 10000.0,
                file: "steps/step-0002.vtu".into(),
            },
        ];
        let xml = collection_xml(&entries);
        let a = xml.find("timestep=\"5000\" group=\"\" part=\"0\" file=\"steps/step-0001.vtu\"");
        let b = xml.find("timestep=\"10000\" group=\"\" part=\"0\" file=\"steps/step-0002.vtu\"");
        assert!(a.is_some() && b.is_some() && a < b, "{xml}");
        assert!(xml.trim_end().ends_with("</VTKFile>"));
        assert_eq!(crate::io::vtu::escape("a&\"<>"), "a&amp;&quot;&lt;&gt;");
    }
}
