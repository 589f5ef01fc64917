//! Session codes and presenter tokens.
//!
//! A code is ten characters from an alphabet of 30 that cannot be misread (no 0/O, 1/I/L, U):
//! 30¹⁰ ≈ 6·10¹⁴ codes, 49 bits — typed from a projector in a few seconds, and beyond guessing in
//! a session's lifetime (at ten thousand guesses a second, finding one running session takes
//! about a thousand years on average). Shown as `ABCDE-FGHJK`; read in any case, with or without
//! the hyphen or spaces. A token is 256 random bits, URL-safe base64.

/// The characters a code is made of.
const CHARS: &[u8] = b"23456789ABCDEFGHJKMNPQRSTVWXYZ";
pub const LEN: usize = 10;

fn random(buf: &mut [u8]) {
    getrandom::fill(buf).expect("the operating system provides randomness");
}

/// A fresh code (canonical: upper case, no hyphen).
pub fn new_code() -> String {
    let n = CHARS.len() as u8;
    // Rejection sampling: only bytes below the largest multiple of the alphabet's size.
    let limit = u8::MAX - (u8::MAX % n);
    let mut out = String::with_capacity(LEN);
    let mut buf = [0u8; 32];
    while out.len() < LEN {
        random(&mut buf);
        for &b in &buf {
            if b < limit && out.len() < LEN {
                out.push(CHARS[usize::from(b % n)] as char);
            }
        }
    }
    out
}

/// A fresh presenter token.
pub fn token() -> String {
    const B64: &[u8; 64] = b"ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789-_";
    let mut bytes = [0u8; 33];
    random(&mut bytes);
    let mut out = String::with_capacity(44);
    for chunk in bytes.chunks(3) {
        let n = (u32::from(chunk[0]) << 16) | (u32::from(chunk[1]) << 8) | u32::from(chunk[2]);
        for shift in [18, 12, 6, 0] {
            out.push(B64[((n >> shift) & 63) as usize] as char);
        }
    }
    out
}

/// The canonical code a user typed, or `None` if it cannot be one.
pub fn parse(typed: &str) -> Option<String> {
    let code: String = typed
        .chars()
        .filter(|c| *c != '-' && !c.is_whitespace())
        .map(|c| c.to_ascii_uppercase())
        .collect();
    (code.len() == LEN && code.bytes().all(|b| CHARS.contains(&b))).then_some(code)
}

/// A canonical code as shown: two groups of five.
pub fn display(code: &str) -> String {
    if code.len() == LEN {
        format!("{}-{}", &code[..5], &code[5..])
    } else {
        code.to_string()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn codes_are_ten_unambiguous_characters_and_read_back_however_typed() {
        assert_eq!(CHARS.len(), 30);
        for _ in 0..200 {
            let c = new_code();
            assert_eq!(c.len(), LEN);
            assert!(!c.contains(['0', 'O', '1', 'I', 'L', 'U']), "{c}");
            assert_eq!(parse(&c).as_deref(), Some(c.as_str()));
            let shown = display(&c);
            assert_eq!(shown.len(), LEN + 1);
            assert_eq!(parse(&shown).as_deref(), Some(c.as_str()));
            assert_eq!(parse(&shown.to_lowercase()).as_deref(), Some(c.as_str()));
            assert_eq!(
                parse(&format!(" {} ", shown.replace('-', " "))).as_deref(),
                Some(c.as_str())
            );
        }
        for bad in [
            "",
            "ABCDE",
            "ABCDE-FGHJK1",
            "ABCDE-FGHJ0",
            "../../etc",
            "ABCDEFGHJKM",
        ] {
            assert_eq!(parse(bad), None, "{bad}");
        }
    }

    #[test]
    fn codes_use_the_whole_alphabet_evenly() {
        let mut seen = [0u32; 256];
        for _ in 0..3000 {
            for b in new_code().bytes() {
                seen[usize::from(b)] += 1;
            }
        }
        // 30,000 draws over 30 characters: 1,000 each, σ ≈ 31.
        for &c in CHARS {
            let n = seen[usize::from(c)];
            assert!((800..1200).contains(&n), "{} drawn {n} times", c as char);
        }
    }

    #[test]
    fn tokens_are_long_and_distinct() {
        let (a, b) = (token(), token());
        assert_eq!(a.len(), 44);
        assert_ne!(a, b);
    }
}
