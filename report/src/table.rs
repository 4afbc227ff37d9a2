//! The tables the report reads, by column name: a missing file is a figure left out, a table
//! without a column it needs is an error naming the file and the column.

use polars::prelude::*;
use std::path::{Path, PathBuf};

/// A bad input: one line, naming the file and, for a table, the column.
#[derive(Debug, thiserror::Error)]
pub enum ReportError {
    #[error("{file}: column '{column}': {message}")]
    Column {
        file: String,
        column: String,
        message: String,
    },
    #[error("{file}: {message}")]
    File { file: String, message: String },
}

impl ReportError {
    pub fn file(path: &Path, message: impl std::fmt::Display) -> ReportError {
        ReportError::File {
            file: path.display().to_string(),
            message: message.to_string(),
        }
    }
}

pub struct Table {
    pub path: PathBuf,
    df: DataFrame,
}

impl Table {
    /// Read `path` if it exists and check that it has `columns`.
    pub fn read(path: &Path, columns: &[&str]) -> Result<Option<Table>, ReportError> {
        if !path.exists() {
            return Ok(None);
        }
        let df = pipeline::table::read_parquet(path).map_err(|e| ReportError::File {
            file: path.display().to_string(),
            message: e
                .strip_prefix(&format!("{}: ", path.display()))
                .unwrap_or(&e)
                .to_string(),
        })?;
        let table = Table {
            path: path.to_path_buf(),
            df,
        };
        for c in columns {
            if !table.has(c) {
                return Err(table.column_error(c, "missing"));
            }
        }
        Ok(Some(table))
    }

    fn column_error(&self, column: &str, message: impl std::fmt::Display) -> ReportError {
        ReportError::Column {
            file: self.path.display().to_string(),
            column: column.into(),
            message: message.to_string(),
        }
    }

    pub fn has(&self, column: &str) -> bool {
        self.df.column(column).is_ok()
    }

    pub fn len(&self) -> usize {
        self.df.height()
    }

    pub fn is_empty(&self) -> bool {
        self.df.height() == 0
    }

    fn column(&self, name: &str) -> Result<&Column, ReportError> {
        self.df
            .column(name)
            .map_err(|_| self.column_error(name, "missing"))
    }

    /// A numeric column as f64 (integers widened, nulls as NaN).
    pub fn f64(&self, name: &str) -> Result<Vec<f64>, ReportError> {
        let c = self.column(name)?;
        if !c.dtype().is_primitive_numeric() && !c.dtype().is_bool() {
            return Err(self.column_error(name, format!("expected numbers, found {}", c.dtype())));
        }
        let cast = c
            .cast(&DataType::Float64)
            .map_err(|e| self.column_error(name, e))?;
        let ca = cast.f64().map_err(|e| self.column_error(name, e))?;
        Ok(ca.into_iter().map(|v| v.unwrap_or(f64::NAN)).collect())
    }

    /// An integer column (steps, indices, node ids).
    pub fn i64(&self, name: &str) -> Result<Vec<i64>, ReportError> {
        let c = self.column(name)?;
        if !c.dtype().is_integer() {
            return Err(self.column_error(name, format!("expected integers, found {}", c.dtype())));
        }
        let cast = c
            .cast(&DataType::Int64)
            .map_err(|e| self.column_error(name, e))?;
        let ca = cast.i64().map_err(|e| self.column_error(name, e))?;
        Ok(ca.into_iter().map(|v| v.unwrap_or(i64::MIN)).collect())
    }

    /// A text column (section, line, site, quantity).
    pub fn str(&self, name: &str) -> Result<Vec<String>, ReportError> {
        let c = self.column(name)?;
        let ca = c
            .str()
            .map_err(|_| self.column_error(name, format!("expected text, found {}", c.dtype())))?;
        Ok(ca
            .into_iter()
            .map(|v| v.unwrap_or_default().to_string())
            .collect())
    }

    /// A flag column: booleans, or integers where non-zero is true.
    pub fn flag(&self, name: &str) -> Result<Vec<bool>, ReportError> {
        let c = self.column(name)?;
        if c.dtype().is_bool() {
            let ca = c.bool().map_err(|e| self.column_error(name, e))?;
            return Ok(ca.into_iter().map(|v| v.unwrap_or(false)).collect());
        }
        Ok(self.f64(name)?.into_iter().map(|v| v != 0.0).collect())
    }
}
