//! A tiny, deterministic CSV writer for numeric tables such as `trajectory.csv`.
//!
//! Layout: one header line of column names, then one line per row: the numeric columns first,
//! then any trailing text columns (e.g. `phase`). Lines end with `\n`; fields are separated by
//! `,`; a field containing `,`, `"`, `\r` or `\n` (or leading/trailing spaces) is quoted RFC 4180
//! style.
//!
//! Numbers use Rust's shortest round-trip formatting, so parsing a field with
//! `str::parse::<f64>` gives back the identical bits (including `-0`): plain decimal
//! (`format!("{}", x)`, e.g. `0.125`, `-3`, `1234.5`) for magnitudes in `[1e-5, 1e16)` and
//! zero, and shortest scientific (`format!("{:e}", x)`, e.g. `1e-7`, `2.5e20`) outside, so
//! that tiny and huge values stay short. Non-finite values are written `NaN`, `inf`, `-inf`
//! (which `parse::<f64>`, Python and pandas all read; a NaN's payload bits are not kept).

use std::fmt;

/// Formats `x` as described in the module docs: shortest text that parses back to the same
/// bits.
pub fn format_f64(x: f64) -> String {
    if x.is_nan() {
        return "NaN".to_string();
    }
    if x.is_infinite() {
        return if x > 0.0 { "inf" } else { "-inf" }.to_string();
    }
    let a = x.abs();
    if a == 0.0 || (1e-5..1e16).contains(&a) {
        format!("{x}")
    } else {
        format!("{x:e}")
    }
}

fn needs_quotes(s: &str) -> bool {
    s.contains([',', '"', '\n', '\r']) || s.starts_with(' ') || s.ends_with(' ')
}

fn push_field(out: &mut String, s: &str) {
    if needs_quotes(s) {
        out.push('"');
        out.push_str(&s.replace('"', "\"\""));
        out.push('"');
    } else {
        out.push_str(s);
    }
}

/// A row had the wrong number of fields.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct CsvError {
    /// 0-based data row index (the header is not counted), or `usize::MAX` for the header.
    pub row: usize,
    /// Explanation.
    pub message: String,
}

impl fmt::Display for CsvError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        if self.row == usize::MAX {
            write!(f, "CSV header: {}", self.message)
        } else {
            write!(f, "CSV row {}: {}", self.row + 1, self.message)
        }
    }
}

impl std::error::Error for CsvError {}

/// Builds a CSV document in memory. Write it out with
/// [`write_atomic`](super::atomic::write_atomic).
///
/// ```
/// use jump_report::export::CsvWriter;
/// let mut w = CsvWriter::new(&["time_s", "com_y_m"], &["phase"]);
/// w.row(&[0.0, 0.93], &["stance"])?;
/// let text = w.finish();
/// assert!(text.starts_with("time_s,com_y_m,phase\n"));
/// # Ok::<(), jump_report::export::CsvError>(())
/// ```
#[derive(Debug, Clone)]
pub struct CsvWriter {
    out: String,
    numeric: usize,
    text: usize,
    rows: usize,
}

impl CsvWriter {
    /// Starts a document with the given numeric column names followed by text column names;
    /// the header line is written immediately.
    pub fn new<S: AsRef<str>, T: AsRef<str>>(numeric_columns: &[S], text_columns: &[T]) -> Self {
        let mut out = String::new();
        let names = numeric_columns
            .iter()
            .map(|s| s.as_ref())
            .chain(text_columns.iter().map(|s| s.as_ref()));
        for (i, name) in names.enumerate() {
            if i > 0 {
                out.push(',');
            }
            push_field(&mut out, name);
        }
        out.push('\n');
        CsvWriter {
            out,
            numeric: numeric_columns.len(),
            text: text_columns.len(),
            rows: 0,
        }
    }

    /// Appends a row. `values` must have one entry per numeric column and `text` one per text
    /// column; otherwise nothing is written and an error is returned.
    pub fn row<T: AsRef<str>>(&mut self, values: &[f64], text: &[T]) -> Result<(), CsvError> {
        if values.len() != self.numeric || text.len() != self.text {
            return Err(CsvError {
                row: self.rows,
                message: format!(
                    "expected {} numbers and {} text fields, got {} and {}",
                    self.numeric,
                    self.text,
                    values.len(),
                    text.len()
                ),
            });
        }
        let mut first = true;
        for &v in values {
            if !first {
                self.out.push(',');
            }
            first = false;
            self.out.push_str(&format_f64(v));
        }
        for t in text {
            if !first {
                self.out.push(',');
            }
            first = false;
            push_field(&mut self.out, t.as_ref());
        }
        self.out.push('\n');
        self.rows += 1;
        Ok(())
    }

    /// The finished document.
    pub fn finish(self) -> String {
        self.out
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A parsed CSV document: the header and the rows as strings (the reader the tests check the
    /// writer with).
    #[derive(Debug, Clone, PartialEq, Eq)]
    struct CsvTable {
        /// Column names.
        header: Vec<String>,
        /// Data rows; each has as many fields as the header.
        rows: Vec<Vec<String>>,
    }

    impl CsvTable {
        /// Parses CSV text as written by [`CsvWriter`] (RFC 4180 quoting, `\n` or `\r\n` line
        /// ends). Every row must have as many fields as the header. An empty document gives an
        /// empty header.
        fn parse(text: &str) -> Result<CsvTable, CsvError> {
            let mut records = Vec::new();
            let mut field = String::new();
            let mut record: Vec<String> = Vec::new();
            let mut chars = text.chars().peekable();
            let mut in_quotes = false;
            let mut any = false;
            while let Some(c) = chars.next() {
                any = true;
                if in_quotes {
                    if c == '"' {
                        if chars.peek() == Some(&'"') {
                            chars.next();
                            field.push('"');
                        } else {
                            in_quotes = false;
                        }
                    } else {
                        field.push(c);
                    }
                    continue;
                }
                match c {
                    '"' if field.is_empty() => in_quotes = true,
                    ',' => record.push(std::mem::take(&mut field)),
                    '\r' if chars.peek() == Some(&'\n') => {}
                    '\n' => {
                        record.push(std::mem::take(&mut field));
                        records.push(std::mem::take(&mut record));
                        any = false;
                    }
                    _ => field.push(c),
                }
            }
            if in_quotes {
                return Err(CsvError {
                    row: records.len().saturating_sub(1),
                    message: "unterminated quoted field".into(),
                });
            }
            if any {
                record.push(field);
                records.push(record);
            }
            let mut it = records.into_iter();
            let header = it.next().unwrap_or_default();
            let mut rows = Vec::new();
            for (i, r) in it.enumerate() {
                if r.len() != header.len() {
                    return Err(CsvError {
                        row: i,
                        message: format!("{} fields, header has {}", r.len(), header.len()),
                    });
                }
                rows.push(r);
            }
            Ok(CsvTable { header, rows })
        }

        /// Index of the column called `name`.
        fn column_index(&self, name: &str) -> Option<usize> {
            self.header.iter().position(|h| h == name)
        }

        /// The column called `name` parsed as `f64`; `None` if there is no such column or a field
        /// is not a number.
        fn column_f64(&self, name: &str) -> Option<Vec<f64>> {
            let i = self.column_index(name)?;
            self.rows.iter().map(|r| r[i].parse::<f64>().ok()).collect()
        }
    }

    /// Deterministic pseudo-random bit patterns covering subnormals, huge and tiny values.
    fn samples() -> Vec<f64> {
        let mut v = vec![
            0.0,
            -0.0,
            1.0,
            -1.0,
            0.1,
            0.2 + 0.1,
            1.0 / 3.0,
            1e-5,
            9.999999999999999e-6,
            1e16,
            9999999999999998.0,
            f64::MIN_POSITIVE,
            f64::MIN_POSITIVE / 3.0, // subnormal
            f64::from_bits(1),       // smallest subnormal
            f64::MAX,
            f64::MIN,
            f64::EPSILON,
            -9.81,
            123456789.125,
        ];
        let mut s: u64 = 0x9E37_79B9_7F4A_7C15;
        for _ in 0..20_000 {
            s ^= s << 13;
            s ^= s >> 7;
            s ^= s << 17;
            let x = f64::from_bits(s);
            if x.is_finite() {
                v.push(x);
            }
            // Also "ordinary" magnitudes, where most real data lives.
            v.push((s >> 11) as f64 / (1u64 << 53) as f64 * 10.0 - 5.0);
        }
        v
    }

    #[test]
    fn format_round_trips_bitwise() {
        for x in samples() {
            let s = format_f64(x);
            let y: f64 = s.parse().unwrap();
            assert_eq!(x.to_bits(), y.to_bits(), "{x:?} -> {s}");
            assert!(s.len() <= 24, "{s} is too long");
        }
        assert_eq!(format_f64(0.125), "0.125");
        assert_eq!(format_f64(-3.0), "-3");
        assert_eq!(format_f64(-0.0), "-0");
        assert_eq!(format_f64(1e-7), "1e-7");
        assert_eq!(format_f64(2.5e20), "2.5e20");
        assert_eq!(format_f64(f64::NAN), "NaN");
        assert_eq!(format_f64(f64::NEG_INFINITY), "-inf");
        assert!("NaN".parse::<f64>().unwrap().is_nan());
        assert_eq!("inf".parse::<f64>().unwrap(), f64::INFINITY);
    }

    #[test]
    fn table_round_trips_bitwise() {
        let xs = samples();
        let cols = ["time_s", "com_y_m", "force_n"];
        let mut w = CsvWriter::new(&cols, &["phase"]);
        let phases = ["stance", "flight", "a \"quoted\", odd\nphase", " padded "];
        for (i, ch) in xs.chunks_exact(3).enumerate() {
            w.row(ch, &[phases[i % phases.len()]]).unwrap();
        }
        let n = xs.chunks_exact(3).count();
        let text = w.finish();
        let t = CsvTable::parse(&text).unwrap();
        assert_eq!(t.header, ["time_s", "com_y_m", "force_n", "phase"]);
        assert_eq!(t.rows.len(), n);
        for (ci, c) in cols.iter().enumerate() {
            let got = t.column_f64(c).unwrap();
            for (ri, g) in got.iter().enumerate() {
                assert_eq!(g.to_bits(), xs[ri * 3 + ci].to_bits());
            }
        }
        for (ri, r) in t.rows.iter().enumerate() {
            assert_eq!(r[3], phases[ri % phases.len()]);
        }
    }

    #[test]
    fn output_is_deterministic_and_exact() {
        let mk = || {
            let mut w = CsvWriter::new(&["time_s", "height_m"], &["phase"]);
            w.row(&[0.0, 1.5], &["stance"]).unwrap();
            w.row(&[0.001, f64::NAN], &["flight"]).unwrap();
            w.finish()
        };
        let a = mk();
        assert_eq!(a, mk());
        assert_eq!(a, "time_s,height_m,phase\n0,1.5,stance\n0.001,NaN,flight\n");
    }

    #[test]
    fn wrong_row_length_is_an_error_and_writes_nothing() {
        let mut w = CsvWriter::new(&["a", "b"], &[] as &[&str]);
        let err = w.row::<&str>(&[1.0], &[]).unwrap_err();
        assert!(err.to_string().contains("expected 2 numbers"), "{err}");
        assert!(w.row(&[1.0, 2.0], &["extra"]).is_err());
        assert_eq!(w.finish(), "a,b\n");
    }

    #[test]
    fn reader_of_the_tests() {
        assert!(CsvTable::parse("").unwrap().header.is_empty());
        let t = CsvTable::parse("a,b\r\n1,2\r\n").unwrap();
        assert_eq!(t.rows, vec![vec!["1".to_string(), "2".to_string()]]);
        assert!(CsvTable::parse("a,b\n1\n").is_err());
        assert!(CsvTable::parse("a\n\"open\n").is_err());
        assert_eq!(t.column_f64("zzz"), None);
    }
}
