//! Numeric CSV tables with named columns: the one reader behind every CSV
//! the engine takes (gridded flows, flow-error series), so every refusal
//! names the line and the column the same way.

use crate::error::EngineError;

/// Reads `text` as CSV with a header containing `columns` (others are
/// ignored), trimming spaces; returns each data row's 1-based line number and
/// its values in `columns` order. `layout` (e.g. `"t_s,u,v"`) goes into the
/// message for a missing column.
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
    let mut rdr = csv::ReaderBuilder::new()
        .trim(csv::Trim::All)
        .flexible(true)
        .from_reader(text.as_bytes());
    let headers = rdr.headers().map_err(|e| err(1, e.to_string()))?.clone();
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
    for (k, rec) in rdr.records().enumerate() {
        let line = k + 2;
        let rec = rec.map_err(|e| err(line, e.to_string()))?;
        let mut vals = Vec::with_capacity(idx.len());
        for &i in &idx {
            let cell = rec
                .get(i)
                .ok_or_else(|| err(line, format!("missing value for column {}", &headers[i])))?;
            let v = cell
                .parse::<f64>()
                .ok()
                .filter(|v| v.is_finite())
                .ok_or_else(|| err(line, format!("column {}: {cell:?} is not a finite number", &headers[i])))?;
            vals.push(v);
        }
        rows.push((line, vals));
    }
    Ok(rows)
}
