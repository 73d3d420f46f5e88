//! Helpers shared by the integration tests that run the binary (`run_*`, `trace_cli`, `plot`,
//! `damaged_dirs`, …): the real binary, scratch directories, and the output tables read back
//! exactly.
#![allow(dead_code)]

use arrow_array::{Array, Float64Array, RecordBatch, StringArray, UInt32Array, UInt64Array};
use parquet::arrow::arrow_reader::ParquetRecordBatchReaderBuilder;
use std::path::{Path, PathBuf};
use std::process::{Command, Output};

pub fn bin() -> Command {
    Command::new(env!("CARGO_BIN_EXE_gearbif"))
}

pub fn gearbif(args: &[&str]) -> Output {
    bin().args(args).output().expect("the binary runs")
}

pub fn stderr(out: &Output) -> String {
    String::from_utf8_lossy(&out.stderr).into_owned()
}

/// Asserts success and returns stderr.
pub fn ok(out: &Output) -> String {
    let err = stderr(out);
    assert!(out.status.success(), "exit {:?}, stderr: {err}", out.status.code());
    err
}

/// A path as the `&str` an argument list wants.
pub fn s(p: &Path) -> &str {
    p.to_str().expect("a UTF-8 path")
}

/// A fresh, empty scratch directory for one test.
pub fn scratch(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("gearbif-run-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// A continuation job that takes a second: the period-1 orbit of a gear under a static load
/// that keeps the teeth in contact (a linear oscillator), continued in B1.
pub const LINEAR_CONTINUATION: &str = r#"name = "continue-linear"
[model]
b0 = 20.0
omega = 1.2
[continuation]
parameter = "model.b1"
range = [3.8, 4.2]
start = { x0 = 30.0, v0 = 0.0 }
step = 0.05
max_step = 0.1
"#;

/// The linear gear of [`LINEAR_CONTINUATION`] (the teeth never part under B0 = 20), swept in
/// B1 over the continuation's range from one start, with the figures `--over` draws on.
pub const LINEAR_SWEEP: &str = r#"name = "linear-b1-sweep"
seed = 1
[model]
b0 = 20.0
omega = 1.2
[run]
transient = 100
record = 10
[sweep]
"model.b1" = { linspace = [3.8, 4.2, 5] }
initial = { list = [[30.0, 0.0]] }
[analysis]
label_periods = 100
[plot]
figures = ["bifurcation", "response"]
width = 640
height = 480
"#;

/// A test job file, by name, in tests/jobs/.
pub fn job(name: &str) -> String {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/jobs").join(name).display().to_string()
}

/// The batches and key-value metadata of a Parquet file.
pub fn read(path: &Path) -> (Vec<RecordBatch>, Vec<(String, String)>) {
    let file = std::fs::File::open(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    let builder = ParquetRecordBatchReaderBuilder::try_new(file).unwrap();
    let kv = builder
        .metadata()
        .file_metadata()
        .key_value_metadata()
        .map(|kv| kv.iter().map(|k| (k.key.clone(), k.value.clone().unwrap_or_default())).collect())
        .unwrap_or_default();
    let batches = builder.build().unwrap().collect::<Result<Vec<_>, _>>().unwrap();
    (batches, kv)
}

/// One cell, exactly: floats by their bits, so that equal means bit-identical.
#[derive(Debug, Clone, PartialEq)]
pub enum Cell {
    U64(u64),
    U32(u32),
    F64(u64),
    Str(String),
    Null,
}

impl Cell {
    pub fn f64(&self) -> f64 {
        match self {
            Cell::F64(b) => f64::from_bits(*b),
            other => panic!("not a float: {other:?}"),
        }
    }
    pub fn u64(&self) -> u64 {
        match self {
            Cell::U64(v) => *v,
            Cell::U32(v) => *v as u64,
            other => panic!("not an integer: {other:?}"),
        }
    }
    pub fn str(&self) -> &str {
        match self {
            Cell::Str(s) => s,
            other => panic!("not a string: {other:?}"),
        }
    }
}

/// A table read back: its column names and types, and its rows.
#[derive(Debug, Clone, PartialEq)]
pub struct Table {
    pub columns: Vec<(String, String)>,
    pub rows: Vec<Vec<Cell>>,
}

impl Table {
    pub fn col(&self, name: &str) -> usize {
        self.columns.iter().position(|(n, _)| n == name).unwrap_or_else(|| panic!("no column {name}"))
    }
    pub fn column(&self, name: &str) -> Vec<Cell> {
        let i = self.col(name);
        self.rows.iter().map(|r| r[i].clone()).collect()
    }
}

fn cell(col: &dyn Array, i: usize) -> Cell {
    if col.is_null(i) {
        return Cell::Null;
    }
    let any = col.as_any();
    if let Some(a) = any.downcast_ref::<UInt64Array>() {
        Cell::U64(a.value(i))
    } else if let Some(a) = any.downcast_ref::<UInt32Array>() {
        Cell::U32(a.value(i))
    } else if let Some(a) = any.downcast_ref::<Float64Array>() {
        Cell::F64(a.value(i).to_bits())
    } else if let Some(a) = any.downcast_ref::<StringArray>() {
        Cell::Str(a.value(i).to_string())
    } else {
        panic!("unexpected column type {:?}", col.data_type())
    }
}

/// The rows of these Parquet files, in order.
pub fn table(paths: &[PathBuf]) -> Table {
    let mut columns = Vec::new();
    let mut rows = Vec::new();
    for p in paths {
        let (batches, _) = read(p);
        for b in batches {
            let cols: Vec<(String, String)> = b
                .schema()
                .fields()
                .iter()
                .map(|f| (f.name().clone(), format!("{:?}", f.data_type())))
                .collect();
            if columns.is_empty() {
                columns = cols;
            } else {
                assert_eq!(columns, cols, "{}: the schema changes between files", p.display());
            }
            for i in 0..b.num_rows() {
                rows.push(b.columns().iter().map(|c| cell(c.as_ref(), i)).collect());
            }
        }
    }
    Table { columns, rows }
}

/// The strobe parts of an output directory, in name order.
pub fn strobe_parts(dir: &Path) -> Vec<PathBuf> {
    let mut parts: Vec<PathBuf> = match std::fs::read_dir(dir.join("strobe")) {
        Ok(rd) => rd.map(|e| e.unwrap().path()).collect(),
        Err(_) => Vec::new(),
    };
    parts.sort();
    parts
}

/// Every file of an output directory (relative path, bytes), manifest excluded.
pub fn tables_bytes(dir: &Path) -> Vec<(String, Vec<u8>)> {
    let mut files =
        vec![dir.join("tasks.parquet"), dir.join("attractors.parquet"), dir.join("windows.parquet")];
    files.extend(strobe_parts(dir));
    files
        .iter()
        .map(|p| (p.strip_prefix(dir).unwrap().display().to_string(), std::fs::read(p).unwrap()))
        .collect()
}

pub fn manifest(dir: &Path) -> serde_json::Value {
    serde_json::from_str(&std::fs::read_to_string(dir.join("manifest.json")).unwrap()).unwrap()
}

/// A curve for [`write_curves`]: its id, kind and points in the two parameters.
pub type TestCurve<'a> = (u32, &'a str, Vec<(f64, f64)>);

/// Writes `curves.parquet` (and, if `codim2` is not empty, `codim2_points.parquet`) into `dir`
/// with SPEC §11's columns over the parameters `names`: each curve `(curve_id, kind, points)`.
pub fn write_curves(dir: &Path, names: [&str; 2], curves: &[TestCurve], codim2: &[(&str, (f64, f64))]) {
    use arrow_array::builder::{Float64Builder, ListBuilder, StringBuilder, UInt32Builder};
    use arrow_array::{ArrayRef, RecordBatch};
    use arrow_schema::{DataType, Field, Schema};
    use std::sync::Arc;
    let write = |path: PathBuf, schema: Schema, cols: Vec<ArrayRef>| {
        let batch = RecordBatch::try_new(Arc::new(schema), cols).unwrap();
        let mut sink = gearbif_store::ParquetSink::create(&path, batch.schema(), &[]).unwrap();
        sink.write(&batch).unwrap();
        sink.finish().unwrap();
    };
    let list =
        |n: &str| Field::new(n, DataType::List(Arc::new(Field::new("item", DataType::Float64, true))), false);
    let (mut id, mut point, mut kind, mut period) =
        (UInt32Builder::new(), UInt32Builder::new(), StringBuilder::new(), UInt32Builder::new());
    let (mut a, mut b) = (Float64Builder::new(), Float64Builder::new());
    let mut x = ListBuilder::new(Float64Builder::new());
    for (c, k, pts) in curves {
        for (i, &(p, q)) in pts.iter().enumerate() {
            id.append_value(*c);
            point.append_value(i as u32);
            kind.append_value(k);
            period.append_value(1);
            a.append_value(p);
            b.append_value(q);
            x.values().append_value(0.0);
            x.append(true);
        }
    }
    let schema = Schema::new(vec![
        Field::new("curve_id", DataType::UInt32, false),
        Field::new("point", DataType::UInt32, false),
        Field::new("kind", DataType::Utf8, false),
        Field::new("period", DataType::UInt32, false),
        Field::new(names[0], DataType::Float64, false),
        Field::new(names[1], DataType::Float64, false),
        list("x"),
    ]);
    let cols: Vec<ArrayRef> = vec![
        Arc::new(id.finish()),
        Arc::new(point.finish()),
        Arc::new(kind.finish()),
        Arc::new(period.finish()),
        Arc::new(a.finish()),
        Arc::new(b.finish()),
        Arc::new(x.finish()),
    ];
    write(dir.join("curves.parquet"), schema, cols);
    if codim2.is_empty() {
        return;
    }
    let (mut kind, mut a, mut b) = (StringBuilder::new(), Float64Builder::new(), Float64Builder::new());
    for (k, (p, q)) in codim2 {
        kind.append_value(k);
        a.append_value(*p);
        b.append_value(*q);
    }
    let schema = Schema::new(vec![
        Field::new("kind", DataType::Utf8, false),
        Field::new(names[0], DataType::Float64, false),
        Field::new(names[1], DataType::Float64, false),
    ]);
    write(
        dir.join("codim2_points.parquet"),
        schema,
        vec![Arc::new(kind.finish()), Arc::new(a.finish()), Arc::new(b.finish())],
    );
}
