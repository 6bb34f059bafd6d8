//! `collisions.csv`: one row per analysed impact, the file `analyse frames`, `records` and
//! `simulate` all write and every reader accepts (docs/architecture.md, "Files the tools exchange").
//!
//! The header begins with exactly [`BASE_COLUMNS`]; a tool may append more columns after them
//! (e.g. the DEM's 3-D values or a rejection reason). Readers take the base columns by name and keep
//! the rest as text.
//!
//! Units are in the column names ([`crate::columns`], docs/columns.md): velocities m/s, angles
//! degrees, omega2 in rev/s (omega/(2 pi)), cv as fractions, qualified 0/1. Files of earlier
//! versions (`track`, `omega2`, `v1`, ...) are read too, their names mapped to the current ones
//! ([`CollisionTable::legacy_names`] lists them, for a note). Normal components (`v1n`, `v2n`) are magnitudes; tangential ones (`v1t`, `v2t`)
//! are signed along the camera's x axis (to the right), so their mean and CV read as Table 4's.

use std::io::{Read, Write};
use std::path::Path;

use thiserror::Error;

use crate::file_error::FileError;

/// The columns every `collisions.csv` begins with, in this order.
pub const BASE_COLUMNS: [&str; 18] = [
    "particle",
    "impact_frame",
    "e",
    "en",
    "et",
    "omega2_rev_s",
    "theta1_deg",
    "theta2_deg",
    "dtheta_deg",
    "v1_m_s",
    "v1n_m_s",
    "v1t_m_s",
    "v2_m_s",
    "v2n_m_s",
    "v2t_m_s",
    "area_cv",
    "aspect_cv",
    "qualified",
];

/// One impact, in the units of the module docs.
#[derive(Clone, Debug, PartialEq)]
pub struct CollisionRow {
    pub track: u64,
    pub impact_frame: u64,
    pub e: f64,
    pub en: f64,
    pub et: f64,
    pub omega2: f64,
    pub theta1: f64,
    pub theta2: f64,
    pub dtheta: f64,
    pub v1: f64,
    pub v1n: f64,
    pub v1t: f64,
    pub v2: f64,
    pub v2n: f64,
    pub v2t: f64,
    pub area_cv: f64,
    pub aspect_cv: f64,
    pub qualified: bool,
    /// |Net spin about the optical axis before impact| (rev/s; NaN when unknown). Not a base
    /// column: read from an `omega1_rev_s` column (earlier `omega1_net` or `omega1`) when the
    /// file has one.
    pub omega1: f64,
    /// Mean silhouette aspect ratio Lmajor/Lminor over the track (NaN when unknown); read from an
    /// `aspect` column when the file has one.
    pub aspect: f64,
}

/// Extra columns a reader takes into [`CollisionRow::omega1`] (absolute value) and
/// [`CollisionRow::aspect`].
pub const OMEGA1_COLUMN: &str = "omega1_rev_s";
pub const ASPECT_COLUMN: &str = "aspect";

/// A column that holds a list per impact: in memory as `a;b;c` under `packed`, on disk in a file
/// of its own with one row per item (`particle`, `impact_frame`, `item`, `value`).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct ListColumn {
    pub packed: &'static str,
    pub item: &'static str,
    pub value: &'static str,
}

/// The list columns: the radii of the clump parts that touched the wall (`contacts.csv`).
pub const LIST_COLUMNS: [ListColumn; 1] = [ListColumn {
    packed: "contact_radii_um",
    item: "contact",
    value: "contact_radius_um",
}];

fn list_column(name: &str) -> Option<&'static ListColumn> {
    LIST_COLUMNS.iter().find(|l| l.packed == name)
}

/// The file beside `table` that holds `list`: `collisions.csv` -> `contacts.csv`,
/// `gt_particles.csv` -> `gt_contacts.csv`, `collisions_ideal.csv` -> `contacts_ideal.csv`.
pub fn list_path(table: &Path, list: &ListColumn) -> std::path::PathBuf {
    let name = table
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_default();
    let what = list.item.to_string() + "s";
    let new = if name.contains("collisions") {
        name.replace("collisions", &what)
    } else if name.contains("particles") {
        name.replace("particles", &what)
    } else {
        format!("{}_{what}.csv", name.trim_end_matches(".csv"))
    };
    table.with_file_name(new)
}

/// The packed values of `list` per row of `table`, from its own file.
fn read_list(
    r: impl Read,
    list: &ListColumn,
    table: &CollisionTable,
    path: &Path,
) -> Result<Vec<String>, CollisionsError> {
    let name = path.display().to_string();
    let mut rdr = csv::ReaderBuilder::new()
        .trim(csv::Trim::All)
        .from_reader(r);
    let header = rdr.headers().map_err(FileError::csv(path))?.clone();
    let want = ["particle", "impact_frame", list.value];
    let mut idx = [0usize; 3];
    for (slot, col) in idx.iter_mut().zip(want) {
        *slot =
            header
                .iter()
                .position(|h| h == col)
                .ok_or_else(|| CollisionsError::MissingColumn {
                    path: name.clone(),
                    column: col,
                    expected: format!("particle,impact_frame,{},{}", list.item, list.value),
                })?;
    }
    let mut items: std::collections::HashMap<(u64, u64), Vec<String>> = Default::default();
    for rec in rdr.records() {
        let rec = rec.map_err(FileError::csv(path))?;
        let line = rec.position().map_or(0, |p| p.line());
        let int = |k: usize| {
            let text = rec.get(idx[k]).unwrap_or("");
            text.parse::<u64>().map_err(|_| CollisionsError::BadValue {
                path: name.clone(),
                line,
                column: want[k].to_string(),
                text: text.to_string(),
            })
        };
        let key = (int(0)?, int(1)?);
        let value = rec.get(idx[2]).unwrap_or("");
        if value.parse::<f64>().is_err() {
            return Err(CollisionsError::BadValue {
                path: name.clone(),
                line,
                column: list.value.to_string(),
                text: value.to_string(),
            });
        }
        items.entry(key).or_default().push(value.to_string());
    }
    let values: Vec<String> = table
        .rows
        .iter()
        .map(|r| {
            items
                .remove(&(r.track, r.impact_frame))
                .map(|v| v.join(";"))
                .unwrap_or_default()
        })
        .collect();
    if let Some(((p, f), v)) = items.iter().next() {
        return Err(CollisionsError::Shape(format!(
            "{name}: {} rows (e.g. particle {p}, impact_frame {f}) match no impact of the table",
            v.len()
        )));
    }
    Ok(values)
}

impl CollisionRow {
    /// A row of `track` with every value unknown (NaN) and not qualified.
    pub fn undefined(track: u64) -> Self {
        let nan = f64::NAN;
        Self {
            track,
            impact_frame: 0,
            e: nan,
            en: nan,
            et: nan,
            omega2: nan,
            theta1: nan,
            theta2: nan,
            dtheta: nan,
            v1: nan,
            v1n: nan,
            v1t: nan,
            v2: nan,
            v2n: nan,
            v2t: nan,
            area_cv: nan,
            aspect_cv: nan,
            qualified: false,
            omega1: nan,
            aspect: nan,
        }
    }

    /// The value of a numeric observable by its name (`omega2`) or its column's (`omega2_rev_s`);
    /// `None` for an unknown name.
    pub fn get(&self, name: &str) -> Option<f64> {
        let name = crate::columns::renamed(name).unwrap_or(name);
        let name = match crate::columns::column(name) {
            Some(c) => c
                .old
                .first()
                .filter(|_| c.unit != "-")
                .copied()
                .unwrap_or(name),
            None => name,
        };
        Some(match name {
            "track" | "particle" => self.track as f64,
            "impact_frame" => self.impact_frame as f64,
            "e" => self.e,
            "en" => self.en,
            "et" => self.et,
            "omega2" => self.omega2,
            "theta1" => self.theta1,
            "theta2" => self.theta2,
            "dtheta" => self.dtheta,
            "v1" => self.v1,
            "v1n" => self.v1n,
            "v1t" => self.v1t,
            "v2" => self.v2,
            "v2n" => self.v2n,
            "v2t" => self.v2t,
            "area_cv" => self.area_cv,
            "aspect_cv" => self.aspect_cv,
            "omega1" | "omega1_net" => self.omega1,
            "aspect" => self.aspect,
            "qualified" => f64::from(u8::from(self.qualified)),
            _ => return None,
        })
    }

    fn base_fields(&self) -> [String; 18] {
        let f = |x: f64| format_value(x);
        [
            self.track.to_string(),
            self.impact_frame.to_string(),
            f(self.e),
            f(self.en),
            f(self.et),
            f(self.omega2),
            f(self.theta1),
            f(self.theta2),
            f(self.dtheta),
            f(self.v1),
            f(self.v1n),
            f(self.v1t),
            f(self.v2),
            f(self.v2n),
            f(self.v2t),
            f(self.area_cv),
            f(self.aspect_cv),
            u8::from(self.qualified).to_string(),
        ]
    }
}

/// Shortest text that reads back to the same f64; NaN (undefined, e.g. et with v1t = 0) as `NaN`.
pub fn format_value(x: f64) -> String {
    let mut out = Vec::with_capacity(24);
    crate::report::number::push_f64(&mut out, x);
    String::from_utf8(out).unwrap_or_default()
}

/// A whole `collisions.csv`: the rows and any columns after the base ones.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct CollisionTable {
    pub rows: Vec<CollisionRow>,
    /// Names of the columns after [`BASE_COLUMNS`].
    pub extra_columns: Vec<String>,
    /// Per row, the text of each extra column (same length as `extra_columns`).
    pub extra: Vec<Vec<String>>,
    /// Column names of an earlier version the file was read with, as `old -> new` (for a note).
    pub legacy_names: Vec<String>,
}

#[derive(Debug, Error)]
pub enum CollisionsError {
    #[error(transparent)]
    File(#[from] FileError),
    #[error("{path}: missing column `{column}` (a collisions.csv begins with {expected})")]
    MissingColumn {
        path: String,
        column: &'static str,
        expected: String,
    },
    #[error("{path}: line {line}, column `{column}`: cannot read `{text}` as a number")]
    BadValue {
        path: String,
        line: u64,
        column: String,
        text: String,
    },
    #[error("extra columns: {0}")]
    Shape(String),
}

impl CollisionTable {
    pub fn from_rows(rows: Vec<CollisionRow>) -> Self {
        let extra = vec![Vec::new(); rows.len()];
        Self {
            rows,
            extra,
            ..Default::default()
        }
    }

    /// Add an extra column (one text per row).
    pub fn push_column(&mut self, name: &str, values: Vec<String>) -> Result<(), CollisionsError> {
        if values.len() != self.rows.len() {
            return Err(CollisionsError::Shape(format!(
                "column `{name}` has {} values for {} rows",
                values.len(),
                self.rows.len()
            )));
        }
        if BASE_COLUMNS.contains(&name) || self.extra_columns.iter().any(|c| c == name) {
            return Err(CollisionsError::Shape(format!(
                "column `{name}` exists already"
            )));
        }
        self.extra_columns.push(name.to_string());
        for (row, v) in self.extra.iter_mut().zip(values) {
            row.push(v);
        }
        Ok(())
    }

    /// Values of an extra column by name, parsed as numbers (`NaN` where unreadable).
    pub fn extra_f64(&self, name: &str) -> Option<Vec<f64>> {
        let i = self.extra_columns.iter().position(|c| c == name)?;
        Some(
            self.extra
                .iter()
                .map(|r| r[i].parse::<f64>().unwrap_or(f64::NAN))
                .collect(),
        )
    }

    /// Indices of the extra columns written to this file (the list columns go to their own).
    fn flat_columns(&self) -> Vec<usize> {
        (0..self.extra_columns.len())
            .filter(|&i| list_column(&self.extra_columns[i]).is_none())
            .collect()
    }

    /// The CSV text of the table, without its list columns ([`LIST_COLUMNS`]; see
    /// [`Self::write_lists_to`]).
    pub fn write_to(&self, w: impl Write) -> Result<(), csv::Error> {
        let mut out = csv::Writer::from_writer(w);
        let flat = self.flat_columns();
        let header: Vec<&str> = BASE_COLUMNS
            .iter()
            .copied()
            .chain(flat.iter().map(|&i| self.extra_columns[i].as_str()))
            .collect();
        out.write_record(&header)?;
        for (row, extra) in self.rows.iter().zip(&self.extra) {
            let base = row.base_fields();
            out.write_record(
                base.iter()
                    .map(String::as_str)
                    .chain(flat.iter().map(|&i| extra[i].as_str())),
            )?;
        }
        out.flush()?;
        Ok(())
    }

    /// The list column `list` as its own CSV, one row per item: `particle`, `impact_frame`, the
    /// item's number and its value ([`LIST_COLUMNS`]). `false` when the table has no such column.
    pub fn write_lists_to(&self, list: &ListColumn, w: impl Write) -> Result<bool, csv::Error> {
        let Some(i) = self.extra_columns.iter().position(|c| c == list.packed) else {
            return Ok(false);
        };
        let mut out = csv::Writer::from_writer(w);
        out.write_record(["particle", "impact_frame", list.item, list.value])?;
        for (row, extra) in self.rows.iter().zip(&self.extra) {
            let (p, f) = (row.track.to_string(), row.impact_frame.to_string());
            for (k, v) in extra[i].split(';').filter(|v| !v.is_empty()).enumerate() {
                out.write_record([p.as_str(), f.as_str(), &k.to_string(), v])?;
            }
        }
        out.flush()?;
        Ok(true)
    }

    /// Write the table to `path` and each list column to its own file beside it ([`list_path`]).
    pub fn write(&self, path: &Path) -> Result<(), CollisionsError> {
        let file = std::fs::File::create(path).map_err(FileError::io(path))?;
        self.write_to(std::io::BufWriter::new(file))
            .map_err(FileError::csv(path))?;
        for list in &LIST_COLUMNS {
            if !self.extra_columns.iter().any(|c| c == list.packed) {
                continue;
            }
            let lp = list_path(path, list);
            let file = std::fs::File::create(&lp).map_err(FileError::io(&lp))?;
            self.write_lists_to(list, std::io::BufWriter::new(file))
                .map_err(FileError::csv(&lp))?;
        }
        Ok(())
    }

    /// Read a table; `name` is used in error messages.
    pub fn read_from(r: impl Read, name: &str) -> Result<Self, CollisionsError> {
        let csv_err = |source| {
            CollisionsError::File(FileError::Csv {
                path: name.to_string(),
                source,
            })
        };
        let mut rdr = csv::ReaderBuilder::new()
            .trim(csv::Trim::All)
            .from_reader(r);
        let read_header = rdr.headers().map_err(csv_err)?.clone();
        let mut legacy_names = Vec::new();
        let header: Vec<&str> = read_header
            .iter()
            .map(|h| match crate::columns::renamed(h) {
                Some(new) if !read_header.iter().any(|o| o == new) => {
                    legacy_names.push(format!("{h} -> {new}"));
                    new
                }
                _ => h,
            })
            .collect();
        let mut index = [0usize; 18];
        for (slot, col) in index.iter_mut().zip(BASE_COLUMNS) {
            *slot = header.iter().position(|h| *h == col).ok_or_else(|| {
                CollisionsError::MissingColumn {
                    path: name.to_string(),
                    column: col,
                    expected: BASE_COLUMNS.join(","),
                }
            })?;
        }
        let extra_idx: Vec<usize> = (0..header.len()).filter(|i| !index.contains(i)).collect();
        let omega1_idx = header.iter().position(|h| *h == OMEGA1_COLUMN);
        let aspect_idx = header.iter().position(|h| *h == ASPECT_COLUMN);
        let mut table = CollisionTable {
            extra_columns: extra_idx.iter().map(|&i| header[i].to_string()).collect(),
            legacy_names,
            ..Default::default()
        };
        for rec in rdr.records() {
            let rec = rec.map_err(csv_err)?;
            let line = rec.position().map_or(0, |p| p.line());
            let num = |k: usize| -> Result<f64, CollisionsError> {
                let text = rec.get(index[k]).unwrap_or("");
                text.parse::<f64>().map_err(|_| CollisionsError::BadValue {
                    path: name.to_string(),
                    line,
                    column: BASE_COLUMNS[k].to_string(),
                    text: text.to_string(),
                })
            };
            let int = |k: usize| -> Result<u64, CollisionsError> {
                let x = num(k)?;
                if x >= 0.0 && x.fract() == 0.0 && x < 1.8e19 {
                    Ok(x as u64)
                } else {
                    Err(CollisionsError::BadValue {
                        path: name.to_string(),
                        line,
                        column: BASE_COLUMNS[k].to_string(),
                        text: rec.get(index[k]).unwrap_or("").to_string(),
                    })
                }
            };
            // An optional column: NaN when absent or empty, an error when not a number.
            let optional = |i: Option<usize>, column: &str| -> Result<f64, CollisionsError> {
                let Some(text) = i.and_then(|i| rec.get(i)).filter(|t| !t.is_empty()) else {
                    return Ok(f64::NAN);
                };
                text.parse::<f64>().map_err(|_| CollisionsError::BadValue {
                    path: name.to_string(),
                    line,
                    column: column.to_string(),
                    text: text.to_string(),
                })
            };
            let qualified = match int(17)? {
                0 => false,
                1 => true,
                _ => {
                    return Err(CollisionsError::BadValue {
                        path: name.to_string(),
                        line,
                        column: "qualified".into(),
                        text: rec.get(index[17]).unwrap_or("").to_string(),
                    });
                }
            };
            table.rows.push(CollisionRow {
                track: int(0)?,
                impact_frame: int(1)?,
                e: num(2)?,
                en: num(3)?,
                et: num(4)?,
                omega2: num(5)?,
                theta1: num(6)?,
                theta2: num(7)?,
                dtheta: num(8)?,
                v1: num(9)?,
                v1n: num(10)?,
                v1t: num(11)?,
                v2: num(12)?,
                v2n: num(13)?,
                v2t: num(14)?,
                area_cv: num(15)?,
                aspect_cv: num(16)?,
                qualified,
                omega1: optional(omega1_idx, OMEGA1_COLUMN)?.abs(),
                aspect: optional(aspect_idx, ASPECT_COLUMN)?,
            });
            table.extra.push(
                extra_idx
                    .iter()
                    .map(|&i| rec.get(i).unwrap_or("").to_string())
                    .collect(),
            );
        }
        Ok(table)
    }

    /// Read `path` and the list files beside it (an older file's packed `;` list column is read
    /// as it is).
    pub fn read(path: &Path) -> Result<Self, CollisionsError> {
        let file = std::fs::File::open(path).map_err(FileError::io(path))?;
        let mut table =
            Self::read_from(std::io::BufReader::new(file), &path.display().to_string())?;
        for list in &LIST_COLUMNS {
            let lp = list_path(path, list);
            if table.extra_columns.iter().any(|c| c == list.packed) || !lp.exists() {
                continue;
            }
            let file = std::fs::File::open(&lp).map_err(FileError::io(&lp))?;
            let values = read_list(std::io::BufReader::new(file), list, &table, &lp)?;
            table.push_column(list.packed, values)?;
        }
        Ok(table)
    }

    /// The qualified rows only (the paper's statistics are over qualified impacts).
    pub fn qualified(&self) -> impl Iterator<Item = &CollisionRow> {
        self.rows.iter().filter(|r| r.qualified)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn row(track: u64, e: f64, q: bool) -> CollisionRow {
        CollisionRow {
            track,
            impact_frame: 40,
            e,
            en: 0.4,
            et: f64::NAN,
            omega2: 250.0,
            theta1: 5.0,
            theta2: 30.5,
            dtheta: 25.5,
            v1: 0.64,
            v1n: 0.635,
            v1t: -0.078,
            v2: 0.33,
            v2n: 0.27,
            v2t: 0.19,
            area_cv: 0.0316,
            aspect_cv: 0.0178,
            qualified: q,
            omega1: 3.5,
            aspect: 1.4,
        }
    }

    #[test]
    fn round_trip_with_extra_columns() {
        let mut t = CollisionTable::from_rows(vec![row(1, 0.512, true), row(7, 0.6, false)]);
        t.push_column("reject_reason", vec!["".into(), "area_cv".into()])
            .unwrap();
        let mut buf = Vec::new();
        t.write_to(&mut buf).unwrap();
        let text = String::from_utf8(buf.clone()).unwrap();
        assert!(text.starts_with(&BASE_COLUMNS.join(",")));
        let back = CollisionTable::read_from(&buf[..], "mem").unwrap();
        // NaN != NaN, so compare through the text form.
        let mut again = Vec::new();
        back.write_to(&mut again).unwrap();
        assert_eq!(buf, again);
        assert_eq!(back.qualified().count(), 1);
        assert_eq!(back.extra_columns, vec!["reject_reason".to_string()]);
        // Without the optional columns omega1 and aspect are unknown.
        assert!(back.rows[0].omega1.is_nan() && back.rows[0].aspect.is_nan());
        // With them: |omega1_rev_s| and the aspect; an empty cell is unknown, a bad one an error.
        t.push_column("omega1_rev_s", vec!["-4.5".into(), "".into()])
            .unwrap();
        t.push_column("aspect", vec!["1.25".into(), "1.5".into()])
            .unwrap();
        let mut buf = Vec::new();
        t.write_to(&mut buf).unwrap();
        let back = CollisionTable::read_from(&buf[..], "mem").unwrap();
        assert_eq!((back.rows[0].omega1, back.rows[0].aspect), (4.5, 1.25));
        assert!(back.rows[1].omega1.is_nan() && back.rows[1].aspect == 1.5);
        let text = String::from_utf8(buf).unwrap().replace(",1.25", ",wide");
        let err = CollisionTable::read_from(text.as_bytes(), "z.csv").unwrap_err();
        assert!(err.to_string().contains("aspect"), "{err}");
    }

    #[test]
    fn missing_column_and_bad_value_are_named() {
        let err = CollisionTable::read_from("particle,e\n1,0.5\n".as_bytes(), "x.csv").unwrap_err();
        assert!(
            err.to_string().contains("missing column `impact_frame`"),
            "{err}"
        );
        let mut buf = Vec::new();
        CollisionTable::from_rows(vec![row(1, 0.5, true)])
            .write_to(&mut buf)
            .unwrap();
        let text = String::from_utf8(buf).unwrap().replace(",0.5,", ",zero,");
        let err = CollisionTable::read_from(text.as_bytes(), "y.csv").unwrap_err();
        assert!(
            err.to_string().contains("`e`") && err.to_string().contains("zero"),
            "{err}"
        );
    }
}
