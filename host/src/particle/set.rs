//! Shape populations: a folder of clump CSV files (`x,y,z,r`, metres), one particle shape each, so
//! the DEM can draw every particle's shape from a set.

use super::{ShapeError, SphereSpec};
use std::path::{Path, PathBuf};

/// One clump of a set, named after its file (without extension).
#[derive(Clone, Debug, PartialEq)]
pub struct NamedClump {
    pub name: String,
    pub path: PathBuf,
    pub spheres: Vec<SphereSpec>,
}

/// Read one clump CSV: header `x,y,z,r`, metres; radii must be positive and finite.
pub fn read_clump(path: &Path) -> Result<Vec<SphereSpec>, ShapeError> {
    let err = |message: String| ShapeError::File {
        path: path.display().to_string(),
        message,
    };
    let mut reader = csv::ReaderBuilder::new()
        .trim(csv::Trim::All)
        .from_path(path)
        .map_err(|e| err(e.to_string()))?;
    let header: Vec<String> = reader
        .headers()
        .map_err(|e| err(e.to_string()))?
        .iter()
        .map(str::to_string)
        .collect();
    if header != ["x", "y", "z", "r"] {
        return Err(err(format!("header {header:?}, expected x,y,z,r")));
    }
    let mut spheres = Vec::new();
    for (line, record) in reader.records().enumerate() {
        let record = record.map_err(|e| err(e.to_string()))?;
        let values: Result<Vec<f64>, _> = record.iter().map(str::parse::<f64>).collect();
        let values = values.map_err(|e| err(format!("row {}: {e}", line + 2)))?;
        let [x, y, z, r] = values[..] else {
            return Err(err(format!(
                "row {}: {} values, expected 4",
                line + 2,
                values.len()
            )));
        };
        if !(r > 0.0 && r.is_finite() && x.is_finite() && y.is_finite() && z.is_finite()) {
            return Err(err(format!(
                "row {}: invalid sphere {x},{y},{z},{r}",
                line + 2
            )));
        }
        spheres.push(SphereSpec {
            centre: [x, y, z],
            radius: r,
        });
    }
    if spheres.is_empty() {
        return Err(err("no spheres".into()));
    }
    Ok(spheres)
}

/// Every `*.csv` in `dir`, sorted by file name. An empty folder is an error.
pub fn load_dir(dir: &Path) -> Result<Vec<NamedClump>, ShapeError> {
    let entries = std::fs::read_dir(dir).map_err(|e| ShapeError::File {
        path: dir.display().to_string(),
        message: e.to_string(),
    })?;
    let mut paths: Vec<PathBuf> = entries
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.is_file() && p.extension().is_some_and(|x| x.eq_ignore_ascii_case("csv")))
        .collect();
    paths.sort();
    if paths.is_empty() {
        return Err(ShapeError::File {
            path: dir.display().to_string(),
            message: "no clump files (*.csv)".into(),
        });
    }
    paths
        .into_iter()
        .map(|path| {
            Ok(NamedClump {
                name: path
                    .file_stem()
                    .map(|s| s.to_string_lossy().into_owned())
                    .unwrap_or_default(),
                spheres: read_clump(&path)?,
                path,
            })
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn loads_sorted_and_names_the_bad_file() {
        let dir = std::env::temp_dir().join(format!("rebound-shape-set-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        std::fs::write(dir.join("b.csv"), "x,y,z,r\n0,0,0,1e-5\n1e-5,0,0,5e-6\n").unwrap();
        std::fs::write(dir.join("a.csv"), "x,y,z,r\n0,0,0,2e-5\n").unwrap();
        let set = load_dir(&dir).unwrap();
        assert_eq!(
            set.iter().map(|c| c.name.as_str()).collect::<Vec<_>>(),
            ["a", "b"]
        );
        assert_eq!(set[1].spheres.len(), 2);
        std::fs::write(dir.join("c.csv"), "x,y,z,r\n0,0,0,-1\n").unwrap();
        let e = load_dir(&dir).unwrap_err().to_string();
        assert!(e.contains("c.csv"), "{e}");
        std::fs::write(dir.join("c.csv"), "x,y,z\n0,0,0\n").unwrap();
        assert!(load_dir(&dir).unwrap_err().to_string().contains("c.csv"));
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
