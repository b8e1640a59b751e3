//! Markdown tables for reports: columns padded to equal width so they read well in a
//! terminal and paste as they are into a README.

/// A table: header and rows of cells.
#[derive(Clone, Debug, Default)]
pub struct Table {
    header: Vec<String>,
    right: Vec<bool>,
    rows: Vec<Vec<String>>,
}

impl Table {
    /// A table with these column headers; a header starting with `>` is right-aligned
    /// (numbers), the `>` is not shown.
    pub fn new(header: &[&str]) -> Table {
        Table {
            header: header
                .iter()
                .map(|h| h.trim_start_matches('>').to_string())
                .collect(),
            right: header.iter().map(|h| h.starts_with('>')).collect(),
            rows: Vec::new(),
        }
    }

    /// Appends a row (missing cells are empty); a `|` in a cell is escaped as `\|` so
    /// that it does not split the cell.
    pub fn row(&mut self, cells: Vec<String>) {
        self.rows.push(cells.into_iter().map(|c| c.replace('|', "\\|")).collect());
    }

    /// The table as Markdown text, ending in a newline.
    pub fn render(&self) -> String {
        let n = self.header.len();
        let cell = |r: &Vec<String>, i: usize| r.get(i).cloned().unwrap_or_default();
        let width: Vec<usize> = (0..n)
            .map(|i| {
                self.rows
                    .iter()
                    .map(|r| cell(r, i).chars().count())
                    .chain([self.header[i].chars().count(), 3])
                    .max()
                    .unwrap_or(3)
            })
            .collect();
        let line = |cells: Vec<String>| {
            let parts: Vec<String> = (0..n)
                .map(|i| {
                    let pad = width[i] - cells[i].chars().count();
                    if self.right[i] {
                        format!("{}{}", " ".repeat(pad), cells[i])
                    } else {
                        format!("{}{}", cells[i], " ".repeat(pad))
                    }
                })
                .collect();
            format!("| {} |\n", parts.join(" | "))
        };
        let mut out = line(self.header.clone());
        let rule: Vec<String> = (0..n)
            .map(|i| {
                if self.right[i] {
                    format!("{}:", "-".repeat(width[i] - 1))
                } else {
                    "-".repeat(width[i])
                }
            })
            .collect();
        out.push_str(&format!("| {} |\n", rule.join(" | ")));
        for r in &self.rows {
            out.push_str(&line((0..n).map(|i| cell(r, i)).collect()));
        }
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn renders_aligned() {
        let mut t = Table::new(&["name", ">N"]);
        t.row(vec!["a".into(), "1.5".into()]);
        t.row(vec!["long".into(), "10".into()]);
        assert_eq!(
            t.render(),
            "| name |   N |\n| ---- | --: |\n| a    | 1.5 |\n| long |  10 |\n"
        );
    }

    #[test]
    fn a_pipe_in_a_cell_is_escaped() {
        let mut t = Table::new(&["note"]);
        t.row(vec!["past |s| = 0.3".into()]);
        assert_eq!(t.render(), "| note             |\n| ---------------- |\n| past \\|s\\| = 0.3 |\n");
    }
}
