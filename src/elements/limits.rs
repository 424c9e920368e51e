//! What reading a catalog may cost, and what stops it.
//!
//! A catalog's parse holds one [`CatalogEntry`] per record it has read, so its
//! memory grows with the number of records, which a small text can make large
//! (a JSON array of zeros, empty CSV rows, empty `<omm/>` elements). Every
//! reader therefore puts its entries into a [`Collector`], which refuses the
//! record past [`ReadLimits::max_sets`] before it is built and checks the
//! cancel token as it goes: the memory of a parse is at most
//! [`parse_memory_bytes`] and its time [`parse_work`], both known from the
//! text's length before it starts.

use super::{CatalogEntry, ElementsError};
use crate::cancel::Cancel;
use crate::work::Work;

/// The bounds of one catalog's parse.
#[derive(Debug, Clone)]
pub struct ReadLimits {
    /// Most element sets (records, or lines that are no set) read; one more is
    /// [`CatalogError::TooManySets`].
    pub max_sets: usize,
    /// Stops the parse when raised ([`CatalogError::Cancelled`]).
    pub cancel: Cancel,
}

impl ReadLimits {
    /// No bound on the number of sets, and a token nobody raises.
    pub fn unbounded() -> Self {
        Self { max_sets: usize::MAX, cancel: Cancel::new() }
    }
}

/// Why a catalog was not read.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum CatalogError {
    /// The document cannot be read at all (its `field` is `omm`).
    #[error(transparent)]
    Unreadable(ElementsError),
    /// It holds more sets than the limit: the parse stopped at the first one past it.
    #[error("more than {limit} element sets; the limit is {limit}")]
    TooManySets {
        /// [`ReadLimits::max_sets`].
        limit: usize,
    },
    /// The token was raised.
    #[error("the parse was cancelled")]
    Cancelled,
}

impl From<ElementsError> for CatalogError {
    fn from(error: ElementsError) -> Self {
        Self::Unreadable(error)
    }
}

/// Memory one entry of a parsed catalog may take, bytes: the entry itself and
/// the text of an error's found and expected values (a name is a copy of the
/// text, counted in [`parse_memory_bytes`] by the text's length).
/// `an_entry_is_within_its_bound` holds the largest the readers make to it.
pub const ENTRY_BYTES: u64 = 1024;

/// The least text one entry takes, bytes, in every encoding: a TLE line that is
/// no set (`x` and its line end), a JSON array item (`0,`), a CSV row (`,`
/// and its line end). An XML record takes at least 6 (`<omm/>`) and a KVN one
/// 17 (`CCSDS_OMM_VERS=1` and its line end).
pub const MIN_ENTRY_TEXT_BYTES: u64 = 2;

/// Bytes of text a parse reads for the cost of one propagation: the ratio of
/// the catalog parse benchmarks (in every encoding) to a propagation's
/// (benches/README.md), rounded down; the misspelling check of an unknown key
/// costs less than its text.
pub const TEXT_BYTES_PER_PROPAGATION: u64 = 16;

/// The most memory the parse of `text_len` bytes may hold, bytes: an entry
/// for every [`MIN_ENTRY_TEXT_BYTES`] of text, at most `max_sets` + 1 of them,
/// each [`ENTRY_BYTES`], and a copy of the text (names and decoded values).
pub fn parse_memory_bytes(text_len: usize, max_sets: usize) -> u64 {
    let entries = (text_len as u64 / MIN_ENTRY_TEXT_BYTES + 1).min(max_sets as u64 + 1);
    entries.saturating_mul(ENTRY_BYTES).saturating_add(text_len as u64)
}

/// The work of parsing `text_len` bytes, in propagations.
pub fn parse_work(text_len: usize) -> Work {
    Work::evaluations((text_len as u64).div_ceil(TEXT_BYTES_PER_PROPAGATION))
}

/// Lines, keys or records read between two looks at the cancel token.
const TICKS_PER_CHECK: u32 = 4096;

/// The entries of a catalog as its reader finds them, within its limits.
#[derive(Debug)]
pub(crate) struct Collector {
    pub(crate) entries: Vec<CatalogEntry>,
    limits: ReadLimits,
    ticks: u32,
}

impl Collector {
    pub(crate) fn new(limits: ReadLimits) -> Self {
        Self { entries: Vec::new(), limits, ticks: 0 }
    }

    /// The index the next entry will have.
    pub(crate) fn next_index(&self) -> usize {
        self.entries.len()
    }

    /// Whether another entry may be added: `Err` past the limit, before the
    /// entry is built.
    pub(crate) fn room(&mut self) -> Result<(), CatalogError> {
        if self.entries.len() >= self.limits.max_sets {
            return Err(CatalogError::TooManySets { limit: self.limits.max_sets });
        }
        self.tick()
    }

    /// Adds an entry that [`Collector::room`] made room for.
    pub(crate) fn push(&mut self, entry: CatalogEntry) {
        self.entries.push(entry);
    }

    /// A line or key read: every [`TICKS_PER_CHECK`], a look at the token.
    pub(crate) fn tick(&mut self) -> Result<(), CatalogError> {
        self.ticks += 1;
        if self.ticks >= TICKS_PER_CHECK {
            self.ticks = 0;
            if self.limits.cancel.is_cancelled() {
                return Err(CatalogError::Cancelled);
            }
        }
        Ok(())
    }

    pub(crate) fn finish(self) -> Vec<CatalogEntry> {
        self.entries
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The entries the readers make of wrong records, the longest messages
    /// among them, are each within [`ENTRY_BYTES`] (a name aside).
    #[test]
    fn an_entry_is_within_its_bound() {
        let kvn = "CCSDS_OMM_VERS = 2.0\nEPOCH = 2023-13-45T99:99:99.123456789012345\nMEAN_MOTION = 1e400\n";
        let mut entries = crate::elements::parse_catalog(&"x".repeat(10_000), true);
        entries.extend(crate::elements::parse_omm_catalog(&serde_json::json!(kvn).to_string()).unwrap());
        entries.extend(
            crate::elements::parse_omm_catalog(r#"[0, {"EPOCH": "2023-07-05T00:00:00", "MEAN_MOTIONN": 1}]"#).unwrap(),
        );
        assert!(entries.len() >= 4);
        for entry in &entries {
            let heap = match &entry.result {
                Err(error) => error.field.capacity() + error.found.capacity() + error.expected.capacity(),
                Ok(_) => 0,
            };
            let bytes = std::mem::size_of::<CatalogEntry>() + heap;
            assert!(bytes as u64 <= ENTRY_BYTES, "{bytes} bytes: {:?}", entry.result);
        }
    }
}
