//! Fixed-capacity names for joints and links, usable without `std`.

use core::fmt;

/// A joint or link name stored inline (at most [`Name::CAPACITY`] bytes of
/// UTF-8), so that a [`Chain`](crate::Chain) needs no heap and works in
/// `no_std`.
///
/// ```
/// use asmc_core::Name;
/// let n = Name::new("right_j0").unwrap();
/// assert_eq!(n.as_str(), "right_j0");
/// assert_eq!(n, "right_j0");
/// assert!(Name::new(&"x".repeat(100)).is_none());
/// ```
#[derive(Clone, Copy, PartialEq, Eq, Hash)]
pub struct Name {
    len: u8,
    buf: [u8; Name::CAPACITY],
}

impl Name {
    /// Longest name stored, in bytes.
    pub const CAPACITY: usize = 63;

    /// The name `s`, or `None` if it is longer than [`Name::CAPACITY`] bytes.
    pub fn new(s: &str) -> Option<Self> {
        if s.len() > Self::CAPACITY {
            return None;
        }
        let mut buf = [0u8; Self::CAPACITY];
        buf[..s.len()].copy_from_slice(s.as_bytes());
        Some(Self {
            len: s.len() as u8,
            buf,
        })
    }

    /// `s` cut to at most [`Name::CAPACITY`] bytes at a character boundary
    /// (for error messages about names that are too long to store).
    pub fn truncated(s: &str) -> Self {
        let mut end = s.len().min(Self::CAPACITY);
        while !s.is_char_boundary(end) {
            end -= 1;
        }
        // Cannot fail: `end` ≤ CAPACITY.
        Self::new(&s[..end]).unwrap_or_default()
    }

    /// The name as a string slice.
    pub fn as_str(&self) -> &str {
        // The buffer always holds a prefix of a `&str` cut at a char boundary.
        core::str::from_utf8(&self.buf[..self.len as usize]).unwrap_or("")
    }
}

impl Default for Name {
    fn default() -> Self {
        Self {
            len: 0,
            buf: [0u8; Self::CAPACITY],
        }
    }
}

impl fmt::Display for Name {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.as_str())
    }
}

impl fmt::Debug for Name {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        fmt::Debug::fmt(self.as_str(), f)
    }
}

impl PartialEq<str> for Name {
    fn eq(&self, other: &str) -> bool {
        self.as_str() == other
    }
}

impl PartialEq<&str> for Name {
    fn eq(&self, other: &&str) -> bool {
        self.as_str() == *other
    }
}

#[cfg(test)]
mod tests {
    use super::Name;

    #[test]
    fn truncation_respects_char_boundaries() {
        let s = "é".repeat(40); // 80 bytes, 2 per char
        let n = Name::truncated(&s);
        assert_eq!(n.as_str().len(), 62);
        assert!(n.as_str().chars().all(|c| c == 'é'));
    }

    #[test]
    fn exact_capacity_fits() {
        let s = "a".repeat(Name::CAPACITY);
        assert_eq!(
            Name::new(&s).map(|n| n.as_str().len()),
            Some(Name::CAPACITY)
        );
    }
}
