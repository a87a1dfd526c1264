//! The reader: banner, size line, data, each complaint naming its line.

use std::path::Path;

use crate::{Entry, Field, Format, MatrixMarket, MtxError, Result, Symmetry};

/// The banner quell expects, for messages.
const BANNER_FORM: &str =
    "%%MatrixMarket matrix <coordinate|array> <real|integer> <general|symmetric>";

/// Reads and checks the Matrix Market file at `path` (see [`parse`]).
///
/// The file is read as bytes and decoded leniently, so a comment in another
/// encoding (an exporter's `°` or `µ` in Latin-1) does not stop the read;
/// the numbers themselves are ASCII.
///
/// # Errors
/// [`MtxError`] without a line if the file cannot be read (with the OS
/// error), with the line at fault for anything [`parse`] refuses.
pub fn read(path: &Path) -> Result<MatrixMarket> {
    let bytes =
        std::fs::read(path).map_err(|e| MtxError::file(path, format!("cannot read: {e}")))?;
    parse(&String::from_utf8_lossy(&bytes), path)
}

/// Parses the text of a Matrix Market file; `path` is only used in messages
/// and kept in the result.
///
/// Accepts what the crate documentation lists, and checks everything it can
/// without holding the full matrix: the banner, the size line, the entry
/// count, every index against the size, every value (a number, finite, whole
/// for `integer`), and that a `symmetric` file keeps to one triangle.
/// Duplicate `coordinate` entries are kept (and summed by the conversions).
///
/// # Errors
/// [`MtxError`] with the 1-based line at fault (no line for an empty file).
pub fn parse(text: &str, path: &Path) -> Result<MatrixMarket> {
    let text = text.strip_prefix('\u{feff}').unwrap_or(text);
    if text.trim().is_empty() {
        return Err(MtxError::file(
            path,
            format!("the file is empty; a Matrix Market file starts with `{BANNER_FORM}`"),
        ));
    }
    // `lines` strips `\n` and `\r\n`; `trim` the blanks exporters pad with.
    let mut lines = text.lines().enumerate().map(|(i, l)| (i + 1, l.trim()));
    let banner = lines.next().map_or("", |(_, first)| first);
    let header = parse_banner(banner, path)?;

    // Lines that carry data: neither blank nor `%` comments.
    let mut data = lines.filter(|&(_, l)| !l.is_empty() && !l.starts_with('%'));
    let Some((size_line, size_text)) = data.next() else {
        let last = text.lines().count().max(1);
        return Err(MtxError::at(
            path,
            last,
            format!(
                "the file ends before the size line (`{}` after the banner)",
                size_form(header.format)
            ),
        ));
    };
    let mut last_line = size_line;
    let size = parse_size(size_text, size_line, &header, path)?;

    let mut reader = DataReader {
        path,
        header,
        nrows: size.nrows,
        ncols: size.ncols,
        triangle: None,
    };
    // Each entry takes at least two bytes (`1\n`), so a lying size line
    // cannot make us reserve more than the file could hold.
    let mut entries = Vec::with_capacity(size.count.min(text.len() / 2));
    let mut position = ArrayPosition::default();
    for (line, l) in data {
        if entries.len() == size.count {
            return Err(MtxError::at(
                path,
                line,
                format!(
                    "one entry too many: the size line (line {size_line}) declares {} entries \
                     and they have all been read",
                    size.count
                ),
            ));
        }
        let entry = match header.format {
            Format::Coordinate => reader.coordinate_entry(l, line)?,
            Format::Array => {
                let (row, col) = position.next(size.nrows, header.symmetry);
                Entry {
                    row,
                    col,
                    value: reader.value_only(l, line)?,
                    line,
                }
            }
        };
        entries.push(entry);
        last_line = line;
    }
    if entries.len() < size.count {
        return Err(MtxError::at(
            path,
            last_line,
            format!(
                "the data ends here after {} of the {} entries the size line (line {size_line}) \
                 declares",
                entries.len(),
                size.count
            ),
        ));
    }
    Ok(MatrixMarket {
        nrows: size.nrows,
        ncols: size.ncols,
        format: header.format,
        field: header.field,
        symmetry: header.symmetry,
        entries,
        path: path.to_path_buf(),
    })
}

/// The three words of the banner quell keeps.
#[derive(Clone, Copy)]
struct Header {
    format: Format,
    field: Field,
    symmetry: Symmetry,
}

fn parse_banner(first: &str, path: &Path) -> Result<Header> {
    let err = |message: String| MtxError::at(path, 1, message);
    let words: Vec<&str> = first.split_ascii_whitespace().collect();
    let is_banner = words
        .first()
        .is_some_and(|w| w.eq_ignore_ascii_case("%%MatrixMarket"));
    if !is_banner {
        return Err(err(format!(
            "not a Matrix Market file: the first line must be `{BANNER_FORM}`, found `{}`",
            excerpt(first)
        )));
    }
    if words.len() != 5 {
        return Err(err(format!(
            "malformed banner: expected `{BANNER_FORM}` (five words), found `{}`",
            excerpt(first)
        )));
    }
    let word = words
        .iter()
        .map(|w| w.to_ascii_lowercase())
        .collect::<Vec<_>>();
    match word[1].as_str() {
        "matrix" => {}
        "vector" => {
            return Err(err(
                "object `vector` is not supported: quell reads matrices (`matrix`)".into(),
            ))
        }
        other => {
            return Err(err(format!(
                "unknown object `{other}` in the banner: expected `matrix`"
            )))
        }
    }
    let format = match word[2].as_str() {
        "coordinate" => Format::Coordinate,
        "array" => Format::Array,
        other => {
            return Err(err(format!(
                "unknown format `{other}` in the banner: expected `coordinate` or `array`"
            )))
        }
    };
    let field =
        match word[3].as_str() {
            "real" => Field::Real,
            "integer" => Field::Integer,
            "complex" => return Err(err(
                "field `complex` is not supported: quell's matrices are real (`real` or `integer`)"
                    .into(),
            )),
            "pattern" => return Err(err(
                "field `pattern` is not supported: a pattern file has no values, and quell needs \
                 the numbers (`real` or `integer`)"
                    .into(),
            )),
            other => {
                return Err(err(format!(
                    "unknown field `{other}` in the banner: expected `real` or `integer`"
                )))
            }
        };
    let symmetry = match word[4].as_str() {
        "general" => Symmetry::General,
        "symmetric" => Symmetry::Symmetric,
        "skew-symmetric" | "hermitian" => {
            return Err(err(format!(
                "symmetry `{}` is not supported: quell reads `general` or `symmetric` matrices",
                word[4]
            )))
        }
        other => {
            return Err(err(format!(
                "unknown symmetry `{other}` in the banner: expected `general` or `symmetric`"
            )))
        }
    };
    Ok(Header {
        format,
        field,
        symmetry,
    })
}

fn size_form(format: Format) -> &'static str {
    match format {
        Format::Coordinate => "rows cols entries",
        Format::Array => "rows cols",
    }
}

/// The size line, with `count` the number of data lines that must follow.
struct Size {
    nrows: usize,
    ncols: usize,
    count: usize,
}

fn parse_size(text: &str, line: usize, header: &Header, path: &Path) -> Result<Size> {
    let err = |message: String| MtxError::at(path, line, message);
    let form = size_form(header.format);
    let words: Vec<&str> = text.split_ascii_whitespace().collect();
    let wanted = match header.format {
        Format::Coordinate => 3,
        Format::Array => 2,
    };
    let numbers: Option<Vec<usize>> = words.iter().map(|w| w.parse().ok()).collect();
    let numbers = match numbers {
        Some(n) if n.len() == wanted => n,
        _ => {
            return Err(err(format!(
                "malformed size line: expected `{form}` ({wanted} non-negative integers) for a \
                 `{}` file, found `{}`",
                header.format,
                excerpt(text)
            )))
        }
    };
    let (nrows, ncols) = (numbers[0], numbers[1]);
    if header.symmetry == Symmetry::Symmetric && nrows != ncols {
        return Err(err(format!(
            "a symmetric matrix must be square, but the size line says {nrows}×{ncols}"
        )));
    }
    let count = match header.format {
        Format::Coordinate => Some(numbers[2]),
        Format::Array => match header.symmetry {
            Symmetry::General => nrows.checked_mul(ncols),
            Symmetry::Symmetric => nrows.checked_mul(nrows + 1).map(|n| n / 2),
        },
    };
    let count = count.ok_or_else(|| err(format!("the size {nrows}×{ncols} is too large")))?;
    Ok(Size {
        nrows,
        ncols,
        count,
    })
}

/// Parses data lines against the header and the size.
struct DataReader<'a> {
    path: &'a Path,
    header: Header,
    nrows: usize,
    ncols: usize,
    /// For `symmetric` files: whether the first off-diagonal entry was above
    /// the diagonal, with its line and 0-based position.
    triangle: Option<(bool, usize, usize, usize)>,
}

impl DataReader<'_> {
    fn coordinate_entry(&mut self, text: &str, line: usize) -> Result<Entry> {
        // No Vec per line: this loop runs once per non-zero of K.
        let mut words = text.split_ascii_whitespace();
        let (Some(row), Some(col), Some(value), None) =
            (words.next(), words.next(), words.next(), words.next())
        else {
            let n = text.split_ascii_whitespace().count();
            return Err(MtxError::at(
                self.path,
                line,
                format!(
                    "expected an entry `row col value`, found {n} word{}: `{}`",
                    if n == 1 { "" } else { "s" },
                    excerpt(text)
                ),
            ));
        };
        let row = self.index(row, "row", self.nrows, line)?;
        let col = self.index(col, "column", self.ncols, line)?;
        let value = self.value(value, line)?;
        if self.header.symmetry == Symmetry::Symmetric && row != col {
            self.check_triangle(row, col, line)?;
        }
        Ok(Entry {
            row,
            col,
            value,
            line,
        })
    }

    fn value_only(&self, text: &str, line: usize) -> Result<f64> {
        let mut words = text.split_ascii_whitespace();
        match (words.next(), words.next()) {
            (Some(value), None) => self.value(value, line),
            _ => Err(MtxError::at(
                self.path,
                line,
                format!(
                    "expected one value per line in an `array` file, found {} words: `{}`",
                    text.split_ascii_whitespace().count(),
                    excerpt(text)
                ),
            )),
        }
    }

    /// A 1-based index checked against `size`, returned 0-based.
    fn index(&self, word: &str, what: &str, size: usize, line: usize) -> Result<usize> {
        let err = |message: String| MtxError::at(self.path, line, message);
        let i: usize = word.parse().map_err(|_| {
            err(format!(
                "{what} index `{}` is not a positive integer",
                excerpt(word)
            ))
        })?;
        if i == 0 || i > size {
            let plural = if what == "row" { "rows" } else { "columns" };
            return Err(err(format!(
                "{what} index {i} is out of range: the matrix is {}×{} (has {size} {plural}, \
                 indices 1..={size})",
                self.nrows, self.ncols
            )));
        }
        Ok(i - 1)
    }

    fn value(&self, word: &str, line: usize) -> Result<f64> {
        let err = |message: String| MtxError::at(self.path, line, message);
        let value = match self.header.field {
            Field::Real => parse_real(word),
            Field::Integer => match word.parse::<i64>() {
                // Integers beyond 2⁵³ round, as any reader holding f64 does.
                Ok(i) => Some(i as f64),
                Err(_) if parse_real(word).is_some() => {
                    return Err(err(format!(
                        "value `{}` is not an integer, but the banner declares `integer`",
                        excerpt(word)
                    )))
                }
                Err(_) => None,
            },
        };
        let value =
            value.ok_or_else(|| err(format!("value `{}` is not a number", excerpt(word))))?;
        if value.is_nan() {
            return Err(err(format!(
                "value `{}` is NaN: quell needs finite matrices",
                excerpt(word)
            )));
        }
        if value.is_infinite() {
            return Err(err(format!(
                "value `{}` is infinite (or beyond ±1.8e308): quell needs finite matrices",
                excerpt(word)
            )));
        }
        Ok(value)
    }

    /// A symmetric file keeps to one triangle: the first off-diagonal entry
    /// decides which, and an entry on the other side is refused.
    fn check_triangle(&mut self, row: usize, col: usize, line: usize) -> Result<()> {
        let upper = row < col;
        match self.triangle {
            None => {
                self.triangle = Some((upper, line, row, col));
                Ok(())
            }
            Some((first_upper, _, _, _)) if first_upper == upper => Ok(()),
            Some((first_upper, first_line, r, c)) => {
                let side = |u: bool| if u { "above" } else { "below" };
                Err(MtxError::at(
                    self.path,
                    line,
                    format!(
                        "entry ({}, {}) is {} the diagonal, but entry ({}, {}) on line \
                         {first_line} is {}: a symmetric file stores one triangle only (the \
                         lower, by the spec), or the matrix is general and mislabelled",
                        row + 1,
                        col + 1,
                        side(upper),
                        r + 1,
                        c + 1,
                        side(first_upper)
                    ),
                ))
            }
        }
    }
}

/// Where the next value of an `array` file goes: column-major, over the
/// whole column for `general`, from the diagonal down for `symmetric`.
#[derive(Default)]
struct ArrayPosition {
    row: usize,
    col: usize,
}

impl ArrayPosition {
    fn next(&mut self, nrows: usize, symmetry: Symmetry) -> (usize, usize) {
        let here = (self.row, self.col);
        self.row += 1;
        if self.row == nrows {
            self.col += 1;
            self.row = match symmetry {
                Symmetry::General => 0,
                Symmetry::Symmetric => self.col,
            };
        }
        here
    }
}

/// An `f64` as Rust, C and Fortran write it: `1.5e3`, `1.5E+03`, and the
/// Fortran forms `1.5D+03`, `1.5d3` and `1.5-300` (the letter dropped when
/// the exponent needs three digits). `nan` and `inf` parse; the caller
/// refuses them.
fn parse_real(word: &str) -> Option<f64> {
    if let Ok(v) = word.parse() {
        return Some(v);
    }
    if let Some(p) = word.find(['d', 'D']) {
        return format!("{}e{}", &word[..p], &word[p + 1..]).parse().ok();
    }
    // `1.5-300`: a sign after the mantissa (which has a point), digits after.
    let p = word.get(1..)?.rfind(['+', '-'])? + 1;
    let (mantissa, exponent) = word.split_at(p);
    let digits = exponent.get(1..)?;
    if mantissa.contains('.') && !digits.is_empty() && digits.bytes().all(|b| b.is_ascii_digit()) {
        return format!("{mantissa}e{exponent}").parse().ok();
    }
    None
}

/// At most 60 characters of `text`, for messages about long garbage lines.
fn excerpt(text: &str) -> String {
    const MAX: usize = 60;
    match text.char_indices().nth(MAX) {
        Some((cut, _)) => format!("{}…", &text[..cut]),
        None => text.to_string(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn reals_in_c_and_fortran_forms() {
        let cases = [
            ("1.5e3", 1.5e3),
            ("-1.5E+03", -1.5e3),
            ("1.5D+03", 1.5e3),
            ("1.5d-3", 1.5e-3),
            ("+.25", 0.25),
            ("3.", 3.0),
            ("1.5-300", 1.5e-300),
            ("-2.25+301", -2.25e301),
            ("7", 7.0),
        ];
        for (text, want) in cases {
            assert_eq!(parse_real(text), Some(want), "{text}");
        }
        for bad in [
            "", "x", "1,5", "1.5e", "15-3", "1.5-", "1.5-3x", "--1", "1e3e3",
        ] {
            assert_eq!(parse_real(bad), None, "{bad}");
        }
    }

    #[test]
    fn array_positions_column_major_and_packed_lower() {
        let mut p = ArrayPosition::default();
        let general: Vec<_> = (0..6).map(|_| p.next(3, Symmetry::General)).collect();
        assert_eq!(general, [(0, 0), (1, 0), (2, 0), (0, 1), (1, 1), (2, 1)]);
        let mut p = ArrayPosition::default();
        let packed: Vec<_> = (0..6).map(|_| p.next(3, Symmetry::Symmetric)).collect();
        assert_eq!(packed, [(0, 0), (1, 0), (2, 0), (1, 1), (2, 1), (2, 2)]);
    }
}
