//! A Slocum sensor table: named sensors and one row of values per cycle, as a
//! `.dba` text file holds them and as a binary file decodes to. Both readers
//! produce one, and [`crate::dba::records`] turns it into fixes, positions and
//! currents, so that a binary file reads exactly as its `.dba` text does.

use crate::error::GliderError;

/// One sensor (column) of a table.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Sensor {
    /// The sensor's name, e.g. `m_gps_lat`.
    pub name: String,
    /// Its units as the glider names them, e.g. `lat`, `m/s`.
    pub units: String,
    /// Bytes per value in the binary file: 1, 2, 4 or 8.
    pub bytes: u8,
}

/// Where a table's rows came from, for messages.
#[derive(Debug, Clone, PartialEq)]
pub(crate) enum RowOrigin {
    /// Text lines: the 1-based line of each row, and of the sensor-name line.
    Lines { rows: Vec<usize>, names: usize },
    /// Binary cycles: row `i` is data cycle `first_cycle + i` (1-based).
    Cycles { first_cycle: usize },
    /// Rows of several files of one segment merged by time.
    Merged,
}

/// Sensors and their values, one row per cycle; NaN where a cycle did not update a sensor.
#[derive(Debug, Clone, PartialEq)]
pub struct SensorTable {
    /// The columns.
    pub sensors: Vec<Sensor>,
    /// One row per cycle, `sensors.len()` values each.
    pub rows: Vec<Vec<f64>>,
    pub(crate) origin: RowOrigin,
}

impl SensorTable {
    /// The column of a sensor.
    pub fn column(&self, name: &str) -> Option<usize> {
        self.sensors.iter().position(|s| s.name == name)
    }

    /// The error for row `i` (its line, or its cycle).
    pub(crate) fn row_error(&self, file: &str, i: usize, message: impl Into<String>) -> GliderError {
        match &self.origin {
            RowOrigin::Lines { rows, .. } => GliderError::line(file, rows.get(i).copied().unwrap_or(0), message),
            RowOrigin::Cycles { first_cycle } => {
                GliderError::file(file, format!("data cycle {}: {}", first_cycle + i, message.into()))
            }
            RowOrigin::Merged => {
                GliderError::file(file, format!("row {} of the merged segment: {}", i + 1, message.into()))
            }
        }
    }

    /// The error for the sensor list (the name line of a text file).
    pub(crate) fn sensor_error(&self, file: &str, message: impl Into<String>) -> GliderError {
        match &self.origin {
            RowOrigin::Lines { names, .. } => GliderError::line(file, *names, message),
            RowOrigin::Cycles { .. } | RowOrigin::Merged => GliderError::file(file, message),
        }
    }

    /// Writes the table as `.dba` text (the `dbd2asc` layout), values with
    /// the shortest digits that read back to the same double.
    pub fn to_dba(&self, filename: &str) -> String {
        let mut out = format!(
            "dbd_label: DBD_ASC(dinkum_binary_data_ascii)file\nencoding_ver: 2\nnum_ascii_tags: 6\nfilename: {filename}\nsensors_per_cycle: {}\nnum_label_lines: 3\n",
            self.sensors.len()
        );
        let join = |f: &dyn Fn(&Sensor) -> String| self.sensors.iter().map(f).collect::<Vec<_>>().join(" ");
        for line in [
            join(&|s| s.name.clone()),
            join(&|s| {
                if s.units.is_empty() {
                    "nodim".into()
                } else {
                    s.units.clone()
                }
            }),
            join(&|s| s.bytes.to_string()),
        ] {
            out.push_str(&line);
            out.push('\n');
        }
        for row in &self.rows {
            let cells: Vec<String> = row
                .iter()
                .map(|v| {
                    if v.is_nan() {
                        "NaN".to_string()
                    } else {
                        format!("{v:?}")
                    }
                })
                .collect();
            out.push_str(&cells.join(" "));
            out.push('\n');
        }
        out
    }
}
