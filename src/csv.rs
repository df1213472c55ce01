//! The one CSV writer behind every file of rows rhcd writes: `simulate --out`,
//! `run --record`, `plant --record` and `solve --out`. One place decides how a
//! number is spelled and what a failed write does, so that the four files
//! read the same and fail the same way.
//!
//! - A cell is the number's `Display` form: the shortest text that reads back
//!   as the same `f64`. A value that is not there (the plan's input at its
//!   last node, the robot's input age before its first input) is a NaN,
//!   written `NaN`, never an empty cell; the infinities are `inf`, `-inf`.
//! - The first write that fails stops the writer: nothing more is written
//!   (a full disk or a closed pipe would fail every row again), the error is
//!   kept, [`CsvWriter::error`] shows it at once and [`CsvWriter::finish`]
//!   returns it. A caller that must go on (the daemon's reporter) reports it
//!   once and drops the writer; one that reports at the end calls `finish`.

use std::fs::{File, OpenOptions};
use std::io::{self, BufWriter, Write};
use std::path::Path;

/// A CSV file being written, buffered.
pub type CsvFile = CsvWriter<BufWriter<File>>;

/// How a file is opened.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Open {
    /// Wait for the file as the OS makes us (a FIFO: for its reader). For
    /// the offline commands, whose rows are worth waiting for.
    Wait,
    /// Never wait: a FIFO without a reader is refused at once, and a write
    /// that cannot go through at once fails (and so stops the writer). For
    /// the real-time loops, which a slow reader must cost rows, never time.
    NoWait,
}

/// Rows of numbers written as CSV to `W`, stopping at the first failed write.
#[derive(Debug)]
pub struct CsvWriter<W: Write> {
    w: W,
    error: Option<io::Error>,
}

impl CsvFile {
    /// Creates `path` (or truncates it), opened as `open` says; no header yet.
    pub fn create(path: &Path, open: Open) -> io::Result<Self> {
        let mut options = OpenOptions::new();
        options.write(true).create(true).truncate(true);
        if open == Open::NoWait {
            use std::os::unix::fs::OpenOptionsExt;
            options.custom_flags(libc::O_NONBLOCK);
        }
        Ok(Self::new(BufWriter::new(options.open(path)?)))
    }

    /// [`CsvFile::create`], then the header `names`.
    pub fn create_with_header(path: &Path, open: Open, names: &[&str]) -> io::Result<Self> {
        let mut file = Self::create(path, open)?;
        file.header(names);
        match file.error.take() {
            Some(e) => Err(e),
            None => Ok(file),
        }
    }
}

impl<W: Write> CsvWriter<W> {
    /// A writer to `w`.
    pub fn new(w: W) -> Self {
        Self { w, error: None }
    }

    /// The header line: the column names, separated by commas.
    pub fn header(&mut self, names: &[&str]) {
        self.write(|w| {
            for (i, name) in names.iter().enumerate() {
                if i > 0 {
                    w.write_all(b",")?;
                }
                w.write_all(name.as_bytes())?;
            }
            w.write_all(b"\n")
        });
    }

    /// One row: the values, separated by commas.
    pub fn row(&mut self, values: impl IntoIterator<Item = f64>) {
        self.write(|w| {
            for (i, v) in values.into_iter().enumerate() {
                if i > 0 {
                    w.write_all(b",")?;
                }
                write!(w, "{v}")?;
            }
            w.write_all(b"\n")
        });
    }

    /// The write that stopped the writer, if one did.
    pub fn error(&self) -> Option<&io::Error> {
        self.error.as_ref()
    }

    /// Flushes; the error that stopped the writer, else the flush's.
    pub fn finish(mut self) -> io::Result<()> {
        match self.error.take() {
            Some(e) => Err(e),
            None => self.w.flush(),
        }
    }

    fn write(&mut self, f: impl FnOnce(&mut W) -> io::Result<()>) {
        if self.error.is_none()
            && let Err(e) = f(&mut self.w)
        {
            self.error = Some(e);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Takes `room` bytes, then fails every write, like a full disk.
    struct Full {
        written: Vec<u8>,
        room: usize,
        attempts: usize,
    }

    impl Write for Full {
        fn write(&mut self, buf: &[u8]) -> io::Result<usize> {
            self.attempts += 1;
            let n = buf.len().min(self.room - self.written.len());
            if n == 0 {
                return Err(io::Error::from_raw_os_error(libc::ENOSPC));
            }
            self.written.extend_from_slice(&buf[..n]);
            Ok(n)
        }
        fn flush(&mut self) -> io::Result<()> {
            Ok(())
        }
    }

    #[test]
    fn numbers_are_spelled_one_way_and_a_missing_one_is_nan() {
        let mut w = CsvWriter::new(Vec::new());
        w.header(&["t", "a", "b"]);
        w.row([0.0, -2.5, 1e-7]);
        w.row([0.001, f64::NAN, f64::INFINITY]);
        w.row([0.1 + 0.2, f64::NEG_INFINITY, 3.0]);
        assert!(w.error().is_none());
        let text = String::from_utf8(w.w).unwrap();
        assert_eq!(
            text,
            "t,a,b\n0,-2.5,0.0000001\n0.001,NaN,inf\n0.30000000000000004,-inf,3\n"
        );
        // Each cell reads back as the value written.
        let cell: f64 = text
            .lines()
            .nth(3)
            .unwrap()
            .split(',')
            .next()
            .unwrap()
            .parse()
            .unwrap();
        assert_eq!(cell, 0.1 + 0.2);
    }

    #[test]
    fn the_first_failed_write_stops_the_writer_with_that_one_error() {
        let full = Full {
            written: Vec::new(),
            room: 8,
            attempts: 0,
        };
        let mut w = CsvWriter::new(full);
        w.header(&["t", "x"]);
        w.row([1.0, 2.0]);
        assert!(w.error().is_none());
        w.row([10.0, 20.0]);
        let e = w.error().expect("the disk is full");
        assert_eq!(e.raw_os_error(), Some(libc::ENOSPC));
        let attempts = w.w.attempts;
        for _ in 0..100 {
            w.row([3.0, 4.0]);
        }
        // Stopped: no write was tried again.
        assert_eq!(w.w.attempts, attempts);
        assert_eq!(w.w.written, b"t,x\n1,2\n");
        let e = w.finish().unwrap_err();
        assert_eq!(e.raw_os_error(), Some(libc::ENOSPC));
    }

    #[test]
    fn a_fifo_without_a_reader_is_refused_at_once_when_we_must_not_wait() {
        let fifo = std::env::temp_dir().join(format!("rhcd-csv-fifo-{}", std::process::id()));
        let c = std::ffi::CString::new(fifo.to_str().unwrap()).unwrap();
        // SAFETY: mkfifo(3) on a NUL-terminated path we own.
        assert_eq!(unsafe { libc::mkfifo(c.as_ptr(), 0o600) }, 0);
        let e = CsvFile::create_with_header(&fifo, Open::NoWait, &["t"]).unwrap_err();
        let _ = std::fs::remove_file(&fifo);
        assert_eq!(e.raw_os_error(), Some(libc::ENXIO));
    }
}
