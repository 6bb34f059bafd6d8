//! Clump files (`x_m,y_m,z_m,r_m`, metres) and shape populations: a folder of clump files, one particle
//! shape each, so the DEM can draw every particle's shape from a set.

use super::{ParticleError, SphereSpec};
use std::io::Read;
use std::path::{Path, PathBuf};

/// One clump of a set, named after its file (without extension).
#[derive(Clone, Debug, PartialEq)]
pub struct NamedClump {
    pub name: String,
    pub path: PathBuf,
    pub spheres: Vec<SphereSpec>,
}

/// Read one clump CSV: `x_m,y_m,z_m,r_m` rows in metres (a header line `x_m,y_m,z_m,r_m`, or an earlier version's `x,y,z,r`, is optional, `#` starts a
/// comment); radii must be positive, every value finite. The format `analyse shape` writes.
pub fn read_clump(path: &Path) -> Result<Vec<SphereSpec>, ParticleError> {
    let file = std::fs::File::open(path).map_err(|e| ParticleError::File {
        path: path.display().to_string(),
        message: e.to_string(),
    })?;
    parse_clump(file, &path.display().to_string())
}

/// [`read_clump`] of text from any reader; `name` names it in errors.
pub fn parse_clump(r: impl Read, name: &str) -> Result<Vec<SphereSpec>, ParticleError> {
    let err = |message: String| ParticleError::File {
        path: name.to_string(),
        message,
    };
    let mut rdr = csv::ReaderBuilder::new()
        .has_headers(false)
        .trim(csv::Trim::All)
        .comment(Some(b'#'))
        .flexible(true)
        .from_reader(r);
    let mut spheres = Vec::new();
    for (k, rec) in rdr.records().enumerate() {
        let rec = rec.map_err(|e| err(e.to_string()))?;
        let line = rec.position().map_or(k as u64 + 1, |p| p.line());
        crate::limits::check(
            "spheres in a clump file",
            spheres.len() as u64 + 1,
            crate::limits::MAX_CLUMP_SPHERES,
        )
        .map_err(|e| err(format!("line {line}: {e}")))?;
        let fields: Vec<&str> = rec.iter().collect();
        // The header (an earlier version's `x,y,z,r` too).
        if k == 0 && (fields == ["x_m", "y_m", "z_m", "r_m"] || fields == ["x", "y", "z", "r"]) {
            continue;
        }
        if fields.len() != 4 {
            return Err(err(format!(
                "line {line}: expected 4 fields x_m,y_m,z_m,r_m, found {}",
                fields.len()
            )));
        }
        let mut v = [0.0f64; 4];
        for (slot, text) in v.iter_mut().zip(&fields) {
            *slot = text.parse().map_err(|_| {
                err(format!(
                    "line {line}: cannot read `{text}` as a number (metres)"
                ))
            })?;
        }
        let [x, y, z, r] = v;
        if !(r > 0.0 && v.iter().all(|c| c.is_finite())) {
            return Err(err(format!(
                "line {line}: sphere {x},{y},{z} with radius {r} (the radius must be > 0, every value finite)"
            )));
        }
        spheres.push(SphereSpec {
            centre: [x, y, z],
            radius: r,
        });
    }
    if spheres.is_empty() {
        return Err(err("no spheres in the file".into()));
    }
    Ok(spheres)
}

/// Every `*.csv` in `dir`, sorted by file name. An empty folder is an error.
pub fn load_dir(dir: &Path) -> Result<Vec<NamedClump>, ParticleError> {
    let entries = std::fs::read_dir(dir).map_err(|e| ParticleError::File {
        path: dir.display().to_string(),
        message: e.to_string(),
    })?;
    let mut paths: Vec<PathBuf> = entries
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.is_file() && p.extension().is_some_and(|x| x.eq_ignore_ascii_case("csv")))
        .collect();
    paths.sort();
    crate::limits::check(
        "clump files in a shape set",
        paths.len() as u64,
        crate::limits::MAX_SHAPE_SET,
    )
    .map_err(|e| ParticleError::File {
        path: dir.display().to_string(),
        message: e.to_string(),
    })?;
    if paths.is_empty() {
        return Err(ParticleError::File {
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

    #[test]
    fn clump_reader_accepts_header_and_comments_and_names_bad_lines() {
        let ok = "x,y,z,r\n0,0,0,1e-5\n# comment\n2e-5,0,0,1e-5\n";
        assert_eq!(parse_clump(ok.as_bytes(), "a.csv").unwrap().len(), 2);
        let err = parse_clump("0,0,0,1e-5\n0,0,zero,1e-5\n".as_bytes(), "b.csv").unwrap_err();
        let text = err.to_string();
        assert!(
            text.contains("b.csv") && text.contains("line 2") && text.contains("zero"),
            "{text}"
        );
        let err = parse_clump("0,0,0\n".as_bytes(), "c.csv").unwrap_err();
        assert!(err.to_string().contains("4 fields"), "{err}");
        let err = parse_clump("0,0,0,-1\n".as_bytes(), "d.csv").unwrap_err();
        assert!(err.to_string().contains("radius"), "{err}");
        assert!(parse_clump("".as_bytes(), "e.csv").is_err());
    }
}
