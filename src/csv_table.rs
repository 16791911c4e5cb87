//! Result tables with a fixed set of columns: one row type per table, serialised by the `csv`
//! crate, so the header is the row type's field names and quoting is the writer's.

use serde::{Serialize, Serializer};

use crate::error::{Error, Result};

/// A number written as Rust's shortest round-trip text (`1`, `0.25`, `1e-7`), as the tables
/// with a dynamic header write theirs, so both kinds of table read the same.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Shortest(pub f64);

impl Serialize for Shortest {
    fn serialize<S: Serializer>(&self, s: S) -> std::result::Result<S::Ok, S::Error> {
        s.collect_str(&self.0)
    }
}

/// `rows` as CSV with a header line; `file` names the table in errors.
pub fn rows_to_csv<T: Serialize>(file: &str, rows: &[T]) -> Result<Vec<u8>> {
    let encode = |e: csv::Error| Error::encode(file.to_string(), e);
    let mut w = csv::Writer::from_writer(Vec::new());
    for row in rows {
        w.serialize(row).map_err(encode)?;
    }
    w.into_inner()
        .map_err(|e| Error::encode(file.to_string(), e.into_error()))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[derive(Serialize)]
    struct Row<'a> {
        name: &'a str,
        value_secs: Shortest,
        maybe: Option<Shortest>,
    }

    #[test]
    fn header_from_field_names_numbers_shortest_text_quoted() {
        let rows = [
            Row {
                name: "a, \"b\"\nc",
                value_secs: Shortest(1.0),
                maybe: None,
            },
            Row {
                name: "d",
                value_secs: Shortest(1e-7),
                maybe: Some(Shortest(0.25)),
            },
        ];
        let text = String::from_utf8(rows_to_csv("t.csv", &rows).unwrap()).unwrap();
        assert_eq!(
            text,
            "name,value_secs,maybe\n\"a, \"\"b\"\"\nc\",1,\nd,0.0000001,0.25\n"
        );
        // And back: the csv reader restores the text field exactly.
        let mut r = csv::Reader::from_reader(text.as_bytes());
        let first = r.records().next().unwrap().unwrap();
        assert_eq!(&first[0], "a, \"b\"\nc");
    }
}
