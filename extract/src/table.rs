//! Row-wise building of the output tables, turned into polars frames and written to Parquet
//! at the end.

use crate::ExtractError;
use polars::prelude::*;
use std::path::Path;

/// One cell of a row.
#[derive(Debug, Clone, Copy)]
pub enum Value<'a> {
    F(f64),
    U(u64),
    S(&'a str),
    B(bool),
}

#[derive(Debug, Clone, PartialEq)]
enum Values {
    F(Vec<f64>),
    U(Vec<u64>),
    S(Vec<String>),
    B(Vec<bool>),
}

/// Columns of fixed names and types, filled a row at a time.
#[derive(Debug, Clone, PartialEq)]
pub struct Table {
    names: Vec<&'static str>,
    columns: Vec<Values>,
}

impl Table {
    /// A table whose columns take their types from the first row pushed.
    pub fn new(names: &[&'static str]) -> Table {
        Table {
            names: names.to_vec(),
            columns: Vec::new(),
        }
    }

    pub fn len(&self) -> usize {
        match self.columns.first() {
            None => 0,
            Some(Values::F(v)) => v.len(),
            Some(Values::U(v)) => v.len(),
            Some(Values::S(v)) => v.len(),
            Some(Values::B(v)) => v.len(),
        }
    }

    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    pub fn push(&mut self, row: &[Value]) {
        assert_eq!(row.len(), self.names.len(), "a value per column");
        if self.columns.is_empty() {
            self.columns = row
                .iter()
                .map(|v| match v {
                    Value::F(_) => Values::F(Vec::new()),
                    Value::U(_) => Values::U(Vec::new()),
                    Value::S(_) => Values::S(Vec::new()),
                    Value::B(_) => Values::B(Vec::new()),
                })
                .collect();
        }
        for (c, v) in self.columns.iter_mut().zip(row) {
            match (c, v) {
                (Values::F(c), Value::F(v)) => c.push(*v),
                (Values::U(c), Value::U(v)) => c.push(*v),
                (Values::S(c), Value::S(v)) => c.push(v.to_string()),
                (Values::B(c), Value::B(v)) => c.push(*v),
                _ => panic!("a column's values keep one type"),
            }
        }
    }

    /// Append `other`'s rows (same columns).
    pub fn append(&mut self, other: Table) {
        assert_eq!(self.names, other.names, "the same columns");
        if self.columns.is_empty() {
            self.columns = other.columns;
            return;
        }
        for (c, o) in self.columns.iter_mut().zip(other.columns) {
            match (c, o) {
                (Values::F(c), Values::F(o)) => c.extend(o),
                (Values::U(c), Values::U(o)) => c.extend(o),
                (Values::S(c), Values::S(o)) => c.extend(o),
                (Values::B(c), Values::B(o)) => c.extend(o),
                _ => panic!("a column's values keep one type"),
            }
        }
    }

    pub fn frame(&self) -> DataFrame {
        let columns = if self.columns.is_empty() {
            // No rows: typed as floats, so that readers still see the documented columns.
            self.names
                .iter()
                .map(|n| Column::new((*n).into(), Vec::<f64>::new()))
                .collect()
        } else {
            self.names
                .iter()
                .zip(&self.columns)
                .map(|(n, c)| match c {
                    Values::F(v) => Column::new((*n).into(), v),
                    Values::U(v) => Column::new((*n).into(), v),
                    Values::S(v) => Column::new((*n).into(), v),
                    Values::B(v) => Column::new((*n).into(), v),
                })
                .collect()
        };
        DataFrame::new(columns).expect("columns of equal length")
    }

    /// Write the table to `dir/file` (Parquet).
    pub fn write(&self, dir: &Path, file: &str) -> Result<(), ExtractError> {
        let path = dir.join(file);
        pipeline::table::write_parquet(&path, &mut self.frame())
            .map_err(|e| ExtractError::output(&path, e))
    }
}
