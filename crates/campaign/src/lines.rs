//! File lines of CSV records: the readers ([`crate::read`], [`crate::raw`]) name a row's
//! line in their messages, counted here from the record's byte offset, since the csv
//! reader's own count is one short in a file with CRLF line ends and skips blank lines.

/// The file lines of records, counted from their byte offsets: a line ends at a line
/// feed, a carriage return and line feed, or a lone carriage return.
pub(crate) struct LineCursor {
    /// Byte offset up to which the line breaks are counted.
    offset: usize,
    /// 1-based line at `offset`.
    line: u64,
}

impl LineCursor {
    /// A cursor at the start of a text that begins on 1-based line `line`.
    pub(crate) fn new(line: u64) -> LineCursor {
        LineCursor { offset: 0, line }
    }

    /// The line of the record at byte `pos` of `text` (the line of its first byte that is
    /// no line break); records must be asked for in file order.
    pub(crate) fn line_of(&mut self, text: &[u8], pos: usize) -> u64 {
        let mut start = pos.max(self.offset).min(text.len());
        while start < text.len() && matches!(text[start], b'\r' | b'\n') {
            start += 1;
        }
        for i in memchr::memchr2_iter(b'\n', b'\r', &text[self.offset..start]) {
            let at = self.offset + i;
            if text[at] == b'\n' || text.get(at + 1) != Some(&b'\n') {
                self.line += 1;
            }
        }
        self.offset = start;
        self.line
    }
}

/// The file line of the header record `headers` read from `bytes` (after any blank lines).
pub(crate) fn header_line(bytes: &[u8], headers: &csv::ByteRecord) -> u64 {
    LineCursor::new(1).line_of(bytes, headers.position().map_or(0, |p| p.byte() as usize))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Each record's line, for line ends of every kind and blank lines between.
    #[test]
    fn lines_count_every_kind_of_line_end() {
        for end in ["\n", "\r\n", "\r"] {
            let text = ["h", "a", "", "", "b", "c"].join(end);
            let mut lines = LineCursor::new(1);
            let starts: Vec<usize> = ["a", "b", "c"].iter().map(|r| text.find(r).unwrap()).collect();
            // A record asked for at the line break before it (as the csv reader places one).
            let got: Vec<u64> = starts.iter().map(|&at| lines.line_of(text.as_bytes(), at - end.len())).collect();
            assert_eq!(got, [2, 5, 6], "{end:?}");
        }
        // Past the end of the text: the line after its last line break.
        assert_eq!(LineCursor::new(3).line_of(b"x\n", 10), 4);
    }
}
