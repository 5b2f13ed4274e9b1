//! The tables of DSSAT-CSM's output files (`PlantGro.OUT`, `SoilWat.OUT`, `SoilNi.OUT`,
//! `Summary.OUT`...).
//!
//! Each run in an output file has a preamble (`*RUN 1 : ...`, ` MODEL : ...`, `!` column notes),
//! then an `@` header naming the columns and one data line per day (per run in `Summary.OUT`),
//! values separated by blanks. Fields are read by whitespace, in header order: the columns after
//! a text value with blanks in it (a treatment name `TNAM` of several words in `Summary.OUT`)
//! are read one field off, so read those only from runs whose names are one word.

use crate::table::parse_number;
use crate::{HeaderLine, Line};

/// One table of an output file: its header and the data lines under it.
#[derive(Debug, Clone)]
pub struct OutputTable<'a> {
    pub header: HeaderLine,
    pub rows: Vec<OutputRow<'a>>,
}

/// One data line of an output table, split into its whitespace-separated fields.
#[derive(Debug, Clone)]
pub struct OutputRow<'a> {
    pub line: Line<'a>,
    pub fields: Vec<&'a str>,
}

impl<'a> OutputTable<'a> {
    /// The tables of an output file, in file order. An `@` line starts a table; its rows are
    /// the lines after it up to the next `@` or `*` line, blank lines and `!` comments skipped.
    /// Lines before the first header (a run's preamble) belong to no table.
    pub fn all(text: &'a str) -> Vec<OutputTable<'a>> {
        let mut tables: Vec<OutputTable<'a>> = Vec::new();
        let mut open = false;
        for line in Line::all(text) {
            if line.is_header() {
                tables.push(OutputTable {
                    header: HeaderLine::parse(line),
                    rows: Vec::new(),
                });
                open = true;
            } else if line.is_section() {
                open = false;
            } else if open && !line.is_blank() && !line.is_comment() {
                let table = tables.last_mut().expect("an open table was pushed");
                table.rows.push(OutputRow {
                    line,
                    fields: line.fields(),
                });
            }
        }
        tables
    }

    /// The value of column `name` (case-insensitive) in `row`: `None` where the header has no
    /// such column, the line stops before it, or its field is not a finite number. DSSAT's
    /// `-99` (no value) is returned as is.
    pub fn value(&self, row: &OutputRow<'_>, name: &str) -> Option<f64> {
        let index = self.header.find(name)?;
        parse_number(row.fields.get(index)?)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const SOILWAT: &str = "\
*SOIL WATER DAILY OUTPUT FILE

*RUN   1        : CROPCRL                   MZCER048 CRLW0001    1
 MODEL          : MZCER048 - Maize
!                                Soil water content (mm3/mm3) by soil depth (cm):
@YEAR DOY   DAS    PREC    IRRC    DTWT    SW1D    SW2D
 1999 114     0       0       0     145   0.189   0.189

 1999 115     1      15       0     148   0.187   0.187
*RUN   2        : CROPCRL                   MZCER048 CRLW0001    2
 MODEL          : MZCER048 - Maize
@YEAR DOY   DAS    PREC    IRRC    DTWT    SW1D
 1999 114     0       3       0  ******   0.201
";

    #[test]
    fn each_header_starts_a_table_of_the_lines_under_it() {
        let tables = OutputTable::all(SOILWAT);
        assert_eq!(tables.len(), 2);
        let first = &tables[0];
        assert_eq!(first.header.names[..3], ["YEAR", "DOY", "DAS"]);
        assert_eq!(first.header.line, 6);
        let lines: Vec<usize> = first.rows.iter().map(|r| r.line.number).collect();
        // the blank line is skipped; `*RUN 2` ends the table, its preamble is in none
        assert_eq!(lines, [7, 9]);
        assert_eq!(tables[1].rows.len(), 1);
        assert!(OutputTable::all("*NO TABLE\n 1 2 3\n").is_empty());
    }

    #[test]
    fn values_are_read_by_column_name() {
        let tables = OutputTable::all(SOILWAT);
        let (first, second) = (&tables[0], &tables[1]);
        let day = &first.rows[1];
        assert_eq!(first.value(day, "DOY"), Some(115.0));
        assert_eq!(first.value(day, "prec"), Some(15.0));
        assert_eq!(first.value(day, "SW2D"), Some(0.187));
        assert_eq!(first.value(day, "NUCM"), None, "no such column");
        let day = &second.rows[0];
        assert_eq!(
            second.value(day, "DTWT"),
            None,
            "an overflowed field is no number"
        );
        assert_eq!(second.value(day, "SW1D"), Some(0.201));
        let short = OutputRow {
            line: day.line,
            fields: day.fields[..2].to_vec(),
        };
        assert_eq!(
            second.value(&short, "PREC"),
            None,
            "the line stops before it"
        );
        let missing = OutputTable::all("@A B\n 1 -99\n");
        assert_eq!(missing[0].value(&missing[0].rows[0], "B"), Some(-99.0));
    }
}
