//! Mutation of seed inputs: the byte-level moves of AFL/libFuzzer (flips,
//! interesting values, inserts, deletes, copies, splices) plus a dictionary
//! of the tokens each format is made of, so mutants stay near the grammar
//! and reach past the first check.

use rand::Rng;
use rand_pcg::Pcg64Mcg;

/// Largest mutant kept, bytes (larger ones are truncated).
pub const MAX_INPUT_BYTES: usize = 1 << 20;

/// Bytes that sit on the edges of integer and character ranges.
const INTERESTING_BYTES: [u8; 10] = [0, 1, 0x7f, 0x80, 0xff, b'-', b'.', b'e', b'\n', b'"'];

/// Numbers as text that parsers must refuse or survive.
const NUMBER_TOKENS: [&str; 14] = [
    "0",
    "-0",
    "1e308",
    "-1e309",
    "1e-320",
    "NaN",
    "inf",
    "-inf",
    "18446744073709551616",
    "-1",
    "4294967295",
    "2e9",
    "0.5",
    "1e400",
];

/// A reproducible stream of mutants of a corpus (for fuzz loops outside this crate, e.g. the app's doors).
pub struct Mutator {
    rng: Pcg64Mcg,
}

impl Mutator {
    /// A mutator whose stream is fixed by `seed`.
    pub fn new(seed: u64) -> Self {
        Self {
            rng: rand::SeedableRng::seed_from_u64(seed),
        }
    }

    /// A mutant of a random member of `corpus` (non-empty), spliced with others of it.
    pub fn next(&mut self, corpus: &[Vec<u8>], dictionary: &[&[u8]]) -> Vec<u8> {
        let parent = &corpus[self.rng.random_range(0..corpus.len())];
        let partner = corpus[self.rng.random_range(0..corpus.len())].clone();
        mutate(&mut self.rng, parent, &[partner], dictionary)
    }
}

/// Returns a mutant of `input`: 1–8 stacked moves; `others` are candidates for splicing,
/// `dictionary` the format's tokens.
pub fn mutate(rng: &mut Pcg64Mcg, input: &[u8], others: &[Vec<u8>], dictionary: &[&[u8]]) -> Vec<u8> {
    let mut out = input.to_vec();
    let moves = 1 + rng.random_range(0..8);
    for _ in 0..moves {
        one_move(rng, &mut out, others, dictionary);
    }
    out.truncate(MAX_INPUT_BYTES);
    out
}

fn one_move(rng: &mut Pcg64Mcg, out: &mut Vec<u8>, others: &[Vec<u8>], dictionary: &[&[u8]]) {
    let len = out.len();
    let pos = |rng: &mut Pcg64Mcg| if len == 0 { 0 } else { rng.random_range(0..len) };
    match rng.random_range(0..11) {
        0 if len > 0 => {
            let i = pos(rng);
            out[i] ^= 1 << rng.random_range(0..8);
        }
        1 if len > 0 => {
            let i = pos(rng);
            out[i] = INTERESTING_BYTES[rng.random_range(0..INTERESTING_BYTES.len())];
        }
        2 if len > 0 => {
            let i = pos(rng);
            out[i] = rng.random();
        }
        3 => {
            let i = pos(rng);
            let n = 1 + rng.random_range(0..16);
            let bytes: Vec<u8> = (0..n).map(|_| rng.random()).collect();
            out.splice(i..i, bytes);
        }
        4 if len > 0 => {
            let i = pos(rng);
            let n = 1 + rng.random_range(0..(len - i).min(64));
            out.drain(i..i + n);
        }
        5 if len > 0 => {
            // Copy a block elsewhere (repeats records, dimensions, rows).
            let i = pos(rng);
            let n = 1 + rng.random_range(0..(len - i).min(256));
            let block = out[i..i + n].to_vec();
            let j = pos(rng);
            out.splice(j..j, block);
        }
        6 if !dictionary.is_empty() => {
            let token = dictionary[rng.random_range(0..dictionary.len())];
            let i = pos(rng);
            out.splice(i..i, token.iter().copied());
        }
        7 => {
            let token = NUMBER_TOKENS[rng.random_range(0..NUMBER_TOKENS.len())].as_bytes();
            replace_number(rng, out, token);
        }
        8 if !others.is_empty() => {
            // Splice: this input's head, another's tail.
            let other = &others[rng.random_range(0..others.len())];
            if !other.is_empty() {
                let cut = pos(rng);
                let from = rng.random_range(0..other.len());
                out.truncate(cut);
                out.extend_from_slice(&other[from..]);
            }
        }
        9 if len > 0 => {
            out.truncate(pos(rng));
        }
        10 if len >= 4 => {
            // A big-endian 32-bit integer set to an edge (NetCDF sizes, counts, offsets).
            let i = rng.random_range(0..len - 3);
            let value: u32 = [0, 1, 0x7fff_ffff, 0x8000_0000, 0xffff_ffff, rng.random()][rng.random_range(0..6)];
            out[i..i + 4].copy_from_slice(&value.to_be_bytes());
        }
        _ => {
            if len > 0 {
                let i = pos(rng);
                out[i] = out[i].wrapping_add(rng.random_range(1..=16));
            }
        }
    }
}

/// Replaces a number (a run of digits, signs, dots and exponents with a digit in it) by `token`;
/// appends `token` when there is none.
fn replace_number(rng: &mut Pcg64Mcg, out: &mut Vec<u8>, token: &[u8]) {
    let in_number = |b: u8| b.is_ascii_digit() || matches!(b, b'.' | b'e' | b'E' | b'-' | b'+');
    let mut runs = Vec::new();
    let mut i = 0;
    while i < out.len() {
        if in_number(out[i]) {
            let start = i;
            while i < out.len() && in_number(out[i]) {
                i += 1;
            }
            if out[start..i].iter().any(u8::is_ascii_digit) {
                runs.push((start, i));
            }
        } else {
            i += 1;
        }
    }
    if runs.is_empty() {
        out.extend_from_slice(token);
        return;
    }
    let (start, end) = runs[rng.random_range(0..runs.len())];
    out.splice(start..end, token.iter().copied());
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::SeedableRng;

    #[test]
    fn mutants_differ_and_are_reproducible() {
        let seed = b"t_s,u,v\n0,0.1,0.2\n3600,0.1,0.2\n".to_vec();
        let run = |s: u64| {
            let mut rng = Pcg64Mcg::seed_from_u64(s);
            (0..200)
                .map(|_| mutate(&mut rng, &seed, &[], &[b","]))
                .collect::<Vec<_>>()
        };
        let a = run(7);
        assert_eq!(a, run(7), "same seed, same mutants");
        let changed = a.iter().filter(|m| **m != seed).count();
        assert!(changed > 190, "{changed} of 200 mutants differ from the seed");
        assert!(a.iter().all(|m| m.len() <= MAX_INPUT_BYTES));
    }

    #[test]
    fn numbers_are_replaced_whole() {
        let mut rng = Pcg64Mcg::seed_from_u64(1);
        let mut text = b"a=12.5e3,b".to_vec();
        replace_number(&mut rng, &mut text, b"NaN");
        assert_eq!(text, b"a=NaN,b");
    }
}
