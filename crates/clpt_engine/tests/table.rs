//! The CSV reader behind every CSV the engine takes: the line numbers it
//! reports are the file's own (blank lines and CRLF included), a BOM and
//! quoted fields are accepted, and non-finite numbers are refused by name.

use clpt_engine::EngineError;
use clpt_engine::base::table::read_numeric;

fn read(text: &str) -> Result<Vec<(usize, Vec<f64>)>, EngineError> {
    read_numeric(text, "f.csv", &["t_s", "u"], "t_s,u")
}

fn line_of(e: EngineError) -> (usize, String) {
    match e {
        EngineError::Input { line, message, .. } => (line, message),
        other => panic!("not an input error: {other}"),
    }
}

#[test]
fn lines_are_the_files_own() {
    // Line 1 header, 2 data, 3 blank, 4 data, 5 blank, 6 bad.
    let text = "t_s,u\n0,1\n\n10,2\n\n20,oops\n";
    let (line, msg) = line_of(read(text).unwrap_err());
    assert_eq!(line, 6, "{msg}");
    assert!(msg.contains("column u") && msg.contains("oops"), "{msg}");
    let ok = read("t_s,u\n0,1\n\n10,2\n").unwrap();
    assert_eq!(ok.iter().map(|r| r.0).collect::<Vec<_>>(), vec![2, 4]);
}

#[test]
fn crlf_bom_and_quotes_are_read() {
    let text = "\u{feff}t_s,u,other\r\n0,\"1.5\",x\r\n\r\n\"10\", 2 ,\"a,b\"\r\n30,oops,\r\n";
    let (line, _) = line_of(read(text).unwrap_err());
    assert_eq!(line, 5, "CRLF lines counted like LF ones");
    let rows = read(&text[..text.find("30,").unwrap()]).unwrap();
    assert_eq!(rows, vec![(2, vec![0.0, 1.5]), (4, vec![10.0, 2.0])]);
}

#[test]
fn non_finite_numbers_are_refused_by_name() {
    for cell in ["NaN", "nan", "inf", "-inf", "infinity", "1e999"] {
        let (line, msg) = line_of(read(&format!("t_s,u\n0,1\n5,{cell}\n")).unwrap_err());
        assert_eq!(line, 3, "{cell}");
        assert!(
            msg.contains("column u") && msg.contains("not a finite number"),
            "{cell}: {msg}"
        );
    }
    let (line, msg) = line_of(read("t_s,v\n0,1\n").unwrap_err());
    assert_eq!(line, 1);
    assert!(msg.contains("missing column \"u\"") && msg.contains("t_s,u"), "{msg}");
}

#[test]
fn a_short_row_names_the_missing_column() {
    let (line, msg) = line_of(read("t_s,u\n0,1\n\n7\n").unwrap_err());
    assert_eq!(line, 4);
    assert!(msg.contains("missing value for column u"), "{msg}");
}
