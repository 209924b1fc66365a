//! A NetCDF file opened through an outside reader (what the browser build
//! does with its second wasm module, src/outside.rs) reads exactly as the
//! same file opened here: format, inspection, every layer's field, a
//! subset, and values at points — on every NetCDF-3 and NetCDF-4 file of
//! tests/data, with the metadata passed through its text wire form as
//! between modules.

use clpt_ocean::outside::{variables_from_wire, variables_to_wire};
use clpt_ocean::stored::through_wire as outside;
use clpt_ocean::{ArrayVariable, AttrValue, Layer, LoadOptions, LonLatBox, OceanFile, StoredType};

const HDF5: &[u8] = b"\x89HDF\r\n\x1a\n";

fn netcdf_test_files() -> Vec<(String, Vec<u8>)> {
    let dir = concat!(env!("CARGO_MANIFEST_DIR"), "/tests/data");
    let mut files: Vec<(String, Vec<u8>)> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|x| x == "nc"))
        .map(|p| {
            (
                p.file_name().unwrap().to_string_lossy().into_owned(),
                std::fs::read(&p).unwrap(),
            )
        })
        .filter(|(_, b)| clpt_ocean::outside::is_netcdf(b))
        .collect();
    files.sort();
    files
}

/// Everything a user can get from an open file, as text (NaN prints as NaN, so masks compare too).
fn everything(file: &OceanFile) -> Vec<String> {
    let mut out = vec![file.format_name().to_string(), format!("{:?}", file.candidates())];
    out.push(format!("{:?}", file.inspect()));
    for layer in [Layer::Surface, Layer::DepthAverage, Layer::Depth(3.0)] {
        let opts = LoadOptions {
            layer,
            ..LoadOptions::default()
        };
        let field = file.load(&opts);
        out.push(format!("{layer:?}: {field:?}"));
        if let Ok(f) = &field {
            let (lon, lat) = f.node_lon_lat(f.ny / 2, f.nx / 2);
            let sub = LoadOptions {
                region: Some(LonLatBox {
                    lon_min_deg: lon - 0.05,
                    lon_max_deg: lon + 0.05,
                    lat_min_deg: lat - 0.05,
                    lat_max_deg: lat + 0.05,
                }),
                ..opts.clone()
            };
            out.push(format!("subset {layer:?}: {:?}", file.load(&sub)));
            let t = f.times_unix_s.first().copied().unwrap_or(0.0);
            let points = [(t, lat, lon), (t + 1800.0, lat + 0.01, lon - 0.02), (t, 89.0, 0.0)];
            out.push(format!(
                "points {layer:?}: {:?}",
                file.velocities_at(layer, None, None, &points)
            ));
        }
    }
    out
}

#[test]
fn every_netcdf_test_file_reads_the_same_through_the_outside_reader() {
    let files = netcdf_test_files();
    let hdf5 = files.iter().filter(|f| f.1.starts_with(HDF5)).count();
    assert!(
        hdf5 >= 3 && files.len() - hdf5 >= 6,
        "the NetCDF-4 and NetCDF-3 files of tests/data: {:?}",
        files.iter().map(|f| &f.0).collect::<Vec<_>>()
    );
    let mut fields = 0;
    for (name, bytes) in &files {
        let here = OceanFile::from_bytes(bytes).map(|f| everything(&f));
        let there = OceanFile::from_outside_with(bytes, outside).map(|f| everything(&f));
        match (&here, &there) {
            (Ok(a), Ok(b)) => {
                assert_eq!(a.len(), b.len(), "{name}");
                for (x, y) in a.iter().zip(b) {
                    assert_eq!(x, y, "{name}");
                }
                fields += a.iter().filter(|s| s.contains(": Ok(")).count();
            }
            (Err(a), Err(b)) => assert_eq!(a.to_string(), b.to_string(), "{name}"),
            _ => panic!("{name}: here {here:?}, through the outside reader {there:?}"),
        }
    }
    assert!(fields >= 12, "some layers of the files load ({fields})");
}

/// A classic file's sizes are the outside reader's to check (its header is
/// only read there): a cut file gets the same one-line refusal both ways.
#[test]
fn a_truncated_netcdf3_file_is_refused_the_same_through_the_outside_reader() {
    let (name, bytes) = netcdf_test_files().into_iter().find(|f| f.0 == "two_pairs.nc").unwrap();
    let cut = &bytes[..bytes.len() * 3 / 4];
    let here = OceanFile::from_bytes(cut).err().map(|e| e.to_string());
    let there = OceanFile::from_outside_with(cut, outside).err().map(|e| e.to_string());
    assert!(
        here.as_deref().is_some_and(
            |e| e.starts_with("not a readable NetCDF file: variable ") && e.contains("truncated or corrupt")
        ),
        "{name}: {here:?}"
    );
    assert_eq!(here, there);
}

#[test]
fn a_truncated_netcdf4_file_is_refused_before_the_outside_reader_sees_it() {
    let (_, bytes) = netcdf_test_files().into_iter().find(|f| f.1.starts_with(HDF5)).unwrap();
    let cut = &bytes[..bytes.len() / 2];
    let called = std::sync::atomic::AtomicBool::new(false);
    let opener = |b: &[u8]| {
        called.store(true, std::sync::atomic::Ordering::SeqCst);
        outside(b)
    };
    let here = OceanFile::from_bytes(cut).err().map(|e| e.to_string());
    let there = OceanFile::from_outside_with(cut, opener).err().map(|e| e.to_string());
    assert!(here.as_deref().is_some_and(|e| e.contains("truncated")), "{here:?}");
    assert_eq!(here, there);
    assert!(!called.load(std::sync::atomic::Ordering::SeqCst));
}

#[test]
fn the_outside_readers_error_is_the_files_error() {
    let (_, bytes) = netcdf_test_files().into_iter().next().unwrap();
    let e = OceanFile::from_outside_with(&bytes, |_: &[u8]| {
        Err("the readers module could not be fetched\n(offline)".to_string())
    })
    .err()
    .map(|e| e.to_string())
    .unwrap_or_default();
    assert!(e.contains("the readers module could not be fetched (offline)"), "{e}");
}

#[test]
fn the_wire_keeps_every_number_bit_for_bit() {
    let vars = vec![ArrayVariable {
        name: "uo".into(),
        dims: vec![("time".into(), 3), ("latitude".into(), 2)],
        dtype: StoredType::I16,
        attributes: vec![
            ("_FillValue".into(), AttrValue::Numbers(vec![f64::NAN], StoredType::F32)),
            (
                "scale_factor".into(),
                AttrValue::Numbers(vec![0.000_610_370_2_f32 as f64, -0.0], StoredType::F64),
            ),
            (
                "big".into(),
                AttrValue::Numbers(vec![9_007_199_254_740_993_f64, f64::INFINITY], StoredType::I64),
            ),
            ("units".into(), AttrValue::Text("m s-1 \"quoted\" ü".into())),
        ],
    }];
    let fmt = clpt_ocean::outside::NetcdfFormat::Nc4Classic;
    let (f, back) = variables_from_wire(&variables_to_wire(fmt, &vars)).unwrap();
    assert_eq!(f, fmt);
    assert_eq!(back.len(), 1);
    assert_eq!(back[0].name, "uo");
    assert_eq!(back[0].dims, vars[0].dims);
    assert_eq!(back[0].dtype, StoredType::I16);
    for ((n1, a1), (n2, a2)) in vars[0].attributes.iter().zip(&back[0].attributes) {
        assert_eq!(n1, n2);
        match (a1, a2) {
            (AttrValue::Numbers(x, t1), AttrValue::Numbers(y, t2)) => {
                assert_eq!(t1, t2);
                let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
                assert_eq!(bits(x), bits(y), "{n1}");
            }
            (AttrValue::Text(a), AttrValue::Text(b)) => assert_eq!(a, b),
            _ => panic!("{n1}: {a1:?} became {a2:?}"),
        }
    }
    assert!(
        variables_from_wire(
            "{\"format\":\"Nc4\",\"variables\":[{\"name\":\"x\",\"dims\":[],\"dtype\":\"complex\",\"attributes\":[]}]}"
        )
        .unwrap_err()
        .contains("variable x: unknown stored type \"complex\"")
    );
}
