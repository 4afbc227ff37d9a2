//! Parquet tables through polars: what every stage writes its tables as, so that polars,
//! pyarrow and pandas read them directly.

use polars::prelude::*;
use std::path::Path;

/// Write `df` to `path` as Parquet, atomically.
pub fn write_parquet(path: &Path, df: &mut DataFrame) -> std::io::Result<()> {
    crate::atomic::write_with(path, |w| {
        ParquetWriter::new(w)
            .finish(df)
            .map(|_| ())
            .map_err(|e| std::io::Error::other(e.to_string()))
    })
}

/// Read a Parquet file into a data frame, with the path in the message on failure.
pub fn read_parquet(path: &Path) -> Result<DataFrame, String> {
    let file = std::fs::File::open(path).map_err(|e| format!("{}: {e}", path.display()))?;
    ParquetReader::new(file)
        .finish()
        .map_err(|e| format!("{}: not a Parquet table: {e}", path.display()))
}

/// Column `name` of a table read back, as reals.
pub fn reals(df: &DataFrame, name: &str) -> PolarsResult<Vec<f64>> {
    Ok(df.column(name)?.f64()?.into_no_null_iter().collect())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn table_round_trips() {
        let dir = std::env::temp_dir().join(format!("pq-test-{}", std::process::id()));
        let path = dir.join("t.parquet");
        let mut df = DataFrame::new(vec![
            Column::new("name".into(), ["a", "b"]),
            Column::new("value".into(), [1.5f64, 2.5]),
        ])
        .unwrap();
        write_parquet(&path, &mut df).unwrap();
        let back = read_parquet(&path).unwrap();
        assert!(back.equals(&df));
        std::fs::remove_dir_all(dir).unwrap();
    }
}
