//! GIF's LZW compression, written for frame differences.
//!
//! A frame of an exported animation is mostly the transparent index (the
//! pixels that did not change) with a few thousand changed pixels strewn
//! through it. A general LZW encoder walks its dictionary once per pixel,
//! so its time grows with the frame's area. This one produces the same
//! codes (plain greedy LZW: the longest dictionary string at each step,
//! GIF's variable code widths, a clear code when the 4096 codes are used
//! up), but crosses a run of the transparent index in one step: the
//! dictionary's strings of that index alone form a chain (a run of n + 1
//! is added only after the run of n), so how far a run reaches into the
//! dictionary is a subtraction. Its time grows with the changed pixels and
//! the runs between them, not with the area.
//!
//! The output is the image data of a GIF frame with its minimum code size
//! first, as [`gif::Frame::make_lzw_pre_encoded`] leaves it and
//! [`gif::Encoder::write_lzw_pre_encoded_frame`] takes it.

/// The most codes GIF allows (12 bits).
const MAX_CODES: usize = 4096;

/// Slots of the dictionary's hash table: twice the codes, so probes are short.
const TABLE_SLOTS: usize = 2 * MAX_CODES;

/// The slot where the search for `key` starts (Fibonacci hashing).
#[inline]
fn home(key: u32) -> usize {
    (key.wrapping_mul(0x9e37_79b9) >> (32 - TABLE_SLOTS.trailing_zeros())) as usize
}

/// An LZW encoder for one minimum code size; reusable from frame to frame
/// (its tables are allocated once).
#[derive(Debug, Clone)]
pub struct LzwEncoder {
    min_code_size: u8,
    /// The dictionary: the code of each string `code` + `symbol`, in an
    /// open-addressed hash table of `key << 12 | child code` entries (the
    /// key is `code << 8 | symbol`, 20 bits; 0 marks a free slot, as no
    /// child's code is 0). At 32 KiB it stays in the first-level cache,
    /// where a table indexed by code and symbol (a megabyte) would miss
    /// it on nearly every changed pixel.
    table: Vec<u32>,
    /// `run_of[j]`: the code of the string of j run symbols (j ≥ 1).
    run_of: Vec<u16>,
    /// How long a run of the run symbol each code stands for, 0 if it is
    /// not such a run.
    run_len: Vec<u16>,
}

impl LzwEncoder {
    /// An encoder of indices below 2^`min_code_size` (2 to 8).
    pub fn new(min_code_size: u8) -> LzwEncoder {
        assert!(
            (2..=8).contains(&min_code_size),
            "GIF's minimum code size is 2 to 8, not {min_code_size}"
        );
        LzwEncoder {
            min_code_size,
            table: vec![0; TABLE_SLOTS],
            run_of: vec![0; MAX_CODES + 1],
            run_len: vec![0; MAX_CODES],
        }
    }

    /// The minimum code size.
    pub fn min_code_size(&self) -> u8 {
        self.min_code_size
    }

    fn clear(&mut self, run_symbol: Option<u8>) {
        self.table.fill(0);
        self.run_len.fill(0);
        if let Some(t) = run_symbol {
            self.run_of[1] = u16::from(t);
            self.run_len[usize::from(t)] = 1;
        }
    }

    /// Appends the minimum code size and the LZW data of `indices` to
    /// `out`. Runs of `run_symbol` (the transparent index) are crossed in
    /// one step; the codes are the same either way.
    pub fn encode(&mut self, indices: &[u8], run_symbol: Option<u8>, out: &mut Vec<u8>) {
        let mcs = u32::from(self.min_code_size);
        debug_assert!(
            indices.iter().all(|&i| u32::from(i) >> mcs == 0),
            "every index fits the minimum code size"
        );
        let clear = 1u32 << mcs;
        let end = clear + 1;
        let mut bits = BitWriter::new(out, self.min_code_size);
        let mut width = mcs + 1;
        bits.put(clear, width);
        self.clear(run_symbol);
        let Some((&first, rest)) = indices.split_first() else {
            bits.put(end, width);
            bits.finish();
            return;
        };
        let t = run_symbol.map_or(u16::MAX, u16::from);
        let mut next = end + 1;
        // The longest run of the run symbol in the dictionary.
        let mut runs = 1usize;
        let mut cur = u32::from(first);
        let mut i = 0;
        while i < rest.len() {
            let s = rest[i];
            let cur_run = usize::from(self.run_len[cur as usize]);
            if u16::from(s) == t && cur_run > 0 {
                // `cur` is a run of the run symbol: extend it as far as the
                // input's run and the dictionary's chain both reach.
                let room = runs - cur_run;
                let ahead = run_length(&rest[i..], s, room + 1);
                let step = ahead.min(room);
                cur = u32::from(self.run_of[cur_run + step]);
                i += step;
                if step == ahead {
                    // The run ended (or the input did) inside the chain.
                    continue;
                }
                // Otherwise the next symbol is the run symbol again, past
                // the chain's end: the general step below adds the next run.
            }
            let key = cur << 8 | u32::from(rest[i]);
            let mut slot = home(key);
            loop {
                let entry = self.table[slot];
                if entry == 0 || entry >> 12 == key {
                    break;
                }
                slot = (slot + 1) % TABLE_SLOTS;
            }
            let entry = self.table[slot];
            if entry != 0 {
                cur = entry & 0xfff;
                i += 1;
                continue;
            }
            bits.put(cur, width);
            // GIF decoders widen codes when the next free code no longer
            // fits (giflib's rule: test before the new entry is counted).
            if next >= 1 << width && width < 12 {
                width += 1;
            }
            if next as usize >= MAX_CODES - 1 {
                bits.put(clear, width);
                width = mcs + 1;
                next = end + 1;
                runs = 1;
                self.clear(run_symbol);
            } else {
                self.table[slot] = key << 12 | next;
                if u16::from(rest[i]) == t && self.run_len[cur as usize] > 0 {
                    // `cur` is the longest run: only it lacks its successor.
                    runs += 1;
                    self.run_of[runs] = next as u16;
                    self.run_len[next as usize] = runs as u16;
                }
                next += 1;
            }
            cur = u32::from(rest[i]);
            i += 1;
        }
        bits.put(cur, width);
        if next >= 1 << width && width < 12 {
            width += 1;
        }
        bits.put(end, width);
        bits.finish();
    }
}

/// How many of the first `max` bytes of `input` equal `symbol` before
/// the first that does not; eight at a time.
fn run_length(input: &[u8], symbol: u8, max: usize) -> usize {
    let input = &input[..max.min(input.len())];
    let eight = u64::from_ne_bytes([symbol; 8]);
    let mut n = 0;
    for chunk in input.chunks_exact(8) {
        let word = u64::from_ne_bytes(chunk.try_into().expect("chunks of 8 bytes"));
        if word != eight {
            break;
        }
        n += 8;
    }
    n + input[n..].iter().take_while(|&&x| x == symbol).count()
}

/// Packs codes least significant bit first, after the minimum code size.
struct BitWriter<'a> {
    out: &'a mut Vec<u8>,
    acc: u64,
    count: u32,
}

impl<'a> BitWriter<'a> {
    fn new(out: &'a mut Vec<u8>, min_code_size: u8) -> BitWriter<'a> {
        out.push(min_code_size);
        BitWriter {
            out,
            acc: 0,
            count: 0,
        }
    }

    #[inline]
    fn put(&mut self, code: u32, width: u32) {
        self.acc |= u64::from(code) << self.count;
        self.count += width;
        while self.count >= 8 {
            self.out.push(self.acc as u8);
            self.acc >>= 8;
            self.count -= 8;
        }
    }

    fn finish(self) {
        if self.count > 0 {
            self.out.push(self.acc as u8);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Decodes LZW data (minimum code size first) with the gif crate's
    /// decoder, by wrapping it in a one-frame GIF of `len` × 1 pixels.
    fn decode(data: &[u8], len: usize) -> Vec<u8> {
        let mut file = Vec::new();
        {
            let palette = vec![0u8; 3 * 256];
            let mut e = gif::Encoder::new(&mut file, len as u16, 1, &palette).expect("encoder");
            let frame = gif::Frame {
                width: len as u16,
                height: 1,
                buffer: data.to_vec().into(),
                ..gif::Frame::default()
            };
            e.write_lzw_pre_encoded_frame(&frame).expect("frame");
        }
        let mut options = gif::DecodeOptions::new();
        options.set_color_output(gif::ColorOutput::Indexed);
        let mut d = options.read_info(&file[..]).expect("a GIF");
        d.read_next_frame()
            .expect("decodes")
            .expect("a frame")
            .buffer
            .to_vec()
    }

    /// A deterministic pseudo-random sequence (xorshift).
    fn noise(seed: u64) -> impl FnMut() -> u64 {
        let mut x = seed;
        move || {
            x ^= x << 13;
            x ^= x >> 7;
            x ^= x << 17;
            x
        }
    }

    #[test]
    fn round_trips_through_the_gif_decoder() {
        let mut rand = noise(0x9e37_79b9_7f4a_7c15);
        // Frame-difference-like input: runs of the transparent index with
        // bursts of colours, long enough to fill the dictionary many times
        // over (every code width, many clears); and pure noise; and runs
        // longer than the dictionary's longest; and the edge cases.
        for mcs in [2u8, 6, 7, 8] {
            let symbols = 1u64 << mcs;
            let t = (symbols - 1) as u8;
            let mut sparse = Vec::new();
            while sparse.len() < 60_000 {
                let run = (rand() % 400) as usize;
                sparse.extend(std::iter::repeat_n(t, run));
                for _ in 0..rand() % 6 {
                    sparse.push((rand() % symbols) as u8);
                }
            }
            let dense: Vec<u8> = (0..30_000).map(|_| (rand() % symbols) as u8).collect();
            let mut long = vec![t; 50_000];
            long[25_000] = 0;
            let cases: [&[u8]; 6] = [&sparse, &dense, &long, &[t], &[0], &[t, t, 0, t, t, t]];
            let mut enc = LzwEncoder::new(mcs);
            for case in cases {
                for run in [Some(t), None] {
                    let mut out = Vec::new();
                    enc.encode(case, run, &mut out);
                    assert_eq!(out[0], mcs);
                    assert!(
                        decode(&out, case.len()) == case,
                        "mcs {mcs}, {} px",
                        case.len()
                    );
                }
            }
        }
    }

    #[test]
    fn crossing_runs_changes_no_code() {
        // The run shortcut is an optimisation only: the same bytes as
        // walking the dictionary pixel by pixel (no run symbol given).
        let mut rand = noise(42);
        let mut input = Vec::new();
        while input.len() < 200_000 {
            input.extend(std::iter::repeat_n(63u8, (rand() % 900) as usize));
            input.push((rand() % 63) as u8);
        }
        let mut enc = LzwEncoder::new(6);
        let (mut fast, mut slow) = (Vec::new(), Vec::new());
        enc.encode(&input, Some(63), &mut fast);
        enc.encode(&input, None, &mut slow);
        assert_eq!(fast, slow);
        // And mostly-transparent input packs small: 200 000 px of runs and
        // ~400 colour pixels.
        assert!(fast.len() < 2_000, "{} bytes", fast.len());
    }

    #[test]
    fn empty_input_is_a_valid_empty_frame() {
        let mut out = Vec::new();
        LzwEncoder::new(2).encode(&[], None, &mut out);
        // Minimum code size 2, then clear (4) and end (5) in 3 bits each.
        assert_eq!(out, [2, 0b101_100]);
    }
}
