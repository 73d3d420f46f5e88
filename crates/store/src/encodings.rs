//! Column encodings that suit the strobe table, for [`crate::ParquetSink::create_with`].

use parquet::basic::Encoding;
use parquet::file::properties::WriterPropertiesBuilder;
use parquet::schema::types::ColumnPath;

/// Encodings for `strobe/part-*.parquet`: the floats `tau`, `x` and `v` split into byte
/// streams (their exponents and high mantissa bytes then compress well under zstd), the
/// strobe index `n`, which counts up by one, delta-encoded; `task_id` keeps its dictionary
/// (it repeats for a whole trajectory). Every reader of Parquet 2.x format reads these.
pub fn strobe_encodings(b: WriterPropertiesBuilder) -> WriterPropertiesBuilder {
    let mut b = b;
    for (col, enc) in [
        ("tau", Encoding::BYTE_STREAM_SPLIT),
        ("x", Encoding::BYTE_STREAM_SPLIT),
        ("v", Encoding::BYTE_STREAM_SPLIT),
        ("n", Encoding::DELTA_BINARY_PACKED),
    ] {
        let path = ColumnPath::from(col);
        b = b.set_column_dictionary_enabled(path.clone(), false).set_column_encoding(path, enc);
    }
    b
}
