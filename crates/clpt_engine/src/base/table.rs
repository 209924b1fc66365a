//! Numeric CSV tables with named columns: the one reader behind every CSV
//! the engine takes (gridded flows, flow-error series), so every refusal
//! names the line and the column the same way.

use crate::base::error::EngineError;

/// Reads `text` as CSV with a header containing `columns` (others are
/// ignored), trimming spaces; returns each data row's 1-based line number in
/// the file and its values in `columns` order. `layout` (e.g. `"t_s,u,v"`)
/// goes into the message for a missing column.
///
/// A UTF-8 byte-order mark, CRLF line ends, quoted fields and blank lines are
/// accepted (blank lines are skipped, and line numbers still count them); a
/// cell that is not a finite number (`NaN`, `inf` included) is refused,
/// naming its line and column.
pub fn read_numeric(
    text: &str,
    source_name: &str,
    columns: &[&str],
    layout: &str,
) -> Result<Vec<(usize, Vec<f64>)>, EngineError> {
    let err = |line: usize, message: String| EngineError::Input {
        source_name: source_name.to_string(),
        line,
        message,
    };
    let text = text.strip_prefix('\u{feff}').unwrap_or(text);
    // The csv crate's own line counter skips blank lines: count from byte offsets instead.
    let lines = LineIndex::new(text);
    // A record's position is taken before the blank lines in front of it: skip them.
    let record_line = |offset: u64| {
        let skipped = text
            .as_bytes()
            .get(offset as usize..)
            .map_or(0, |rest| rest.iter().take_while(|&&b| b == b'\n' || b == b'\r').count());
        lines.line_at(offset + skipped as u64)
    };
    let mut rdr = csv::ReaderBuilder::new()
        .trim(csv::Trim::All)
        .flexible(true)
        .from_reader(text.as_bytes());
    let headers = rdr
        .headers()
        .map_err(|e| err(e.position().map_or(1, |p| record_line(p.byte())), e.to_string()))?
        .clone();
    let idx = columns
        .iter()
        .map(|name| {
            headers
                .iter()
                .position(|h| h == *name)
                .ok_or_else(|| err(1, format!("missing column {name:?}; the header must be {layout}")))
        })
        .collect::<Result<Vec<usize>, EngineError>>()?;
    let mut rows = Vec::new();
    let mut record = csv::StringRecord::new();
    loop {
        match rdr.read_record(&mut record) {
            Ok(false) => break,
            Ok(true) => {}
            Err(e) => {
                let line = e
                    .position()
                    .map_or_else(|| record_line(rdr.position().byte()), |p| record_line(p.byte()));
                return Err(err(line, e.to_string()));
            }
        }
        let line = record.position().map_or(0, |p| record_line(p.byte()));
        let mut vals = Vec::with_capacity(idx.len());
        for &i in &idx {
            let name = &headers[i];
            let cell = record
                .get(i)
                .ok_or_else(|| err(line, format!("missing value for column {name}")))?;
            let v = match cell.parse::<f64>() {
                Ok(v) if v.is_finite() => v,
                Ok(_) => {
                    return Err(err(
                        line,
                        format!("column {name}: {cell:?} is not a finite number (NaN and infinities are refused)"),
                    ));
                }
                Err(_) => return Err(err(line, format!("column {name}: {cell:?} is not a finite number"))),
            };
            vals.push(v);
        }
        rows.push((line, vals));
    }
    Ok(rows)
}

/// Byte offsets of the line starts of a text, for 1-based line numbers.
struct LineIndex(Vec<u64>);

impl LineIndex {
    fn new(text: &str) -> Self {
        let starts = std::iter::once(0)
            .chain(
                text.bytes()
                    .enumerate()
                    .filter(|&(_, b)| b == b'\n')
                    .map(|(i, _)| i as u64 + 1),
            )
            .collect();
        Self(starts)
    }

    /// The 1-based line holding byte `offset`.
    fn line_at(&self, offset: u64) -> usize {
        self.0.partition_point(|&start| start <= offset).max(1)
    }
}
