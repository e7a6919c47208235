#!/usr/bin/python3
"""Reference tables for clip_tokenizer_test.cc, computed with CLIP's own rules.

CLIP (openai/CLIP, clip/simple_tokenizer.py) cleans text with ftfy and
html.unescape, collapses whitespace with the `regex` module, lower-cases with
Python's str.lower() and splits with a `regex` pattern compiled with
IGNORECASE before byte-level BPE. This script applies the same rules (without
ftfy, which robohop does not apply) so that the C++ tests can compare against
them at test time. Run it with /usr/bin/python3.

  clip_reference.py lower           code points whose str.lower() is not the
                                    code point itself: "CP LOWER..." (hex)
  clip_reference.py classes         run-length table "FIRST LAST CLASS" of the
                                    split pattern's classes (needs `regex`)
  clip_reference.py encode VOCAB [--seed S] [--count N] [TEXT...]
                                    random mixed-script strings (or the given
                                    TEXTs): "HEX_UTF8<TAB>IDS" (needs `regex`)

Exit status 3 (with a message on stderr) when the `regex` module is missing.
"""
import gzip
import html
import random
import sys
import unicodedata

PATTERN = (r"""<\|startoftext\|>|<\|endoftext\|>|'s|'t|'re|'ve|'m|'ll|'d|"""
           r"""[\p{L}]+|[\p{N}]|[^\s\p{L}\p{N}]+""")
NO_REGEX_EXIT = 3


def import_regex():
    try:
        import regex
    except ImportError:
        sys.stderr.write("the Python 'regex' module is missing (Debian package python3-regex)\n")
        sys.exit(NO_REGEX_EXIT)
    return regex


def code_points():
    for cp in range(0x110000):
        if not 0xD800 <= cp <= 0xDFFF:
            yield cp


def cmd_lower():
    checked = 0
    for cp in code_points():
        checked += 1
        low = chr(cp).lower()
        if low != chr(cp):
            print("%X %s" % (cp, " ".join("%X" % ord(c) for c in low)))
    print("# checked %d" % checked)


def cmd_classes():
    # One letter per code point: which part of CLIP's pattern matches it on
    # its own (with CLIP's IGNORECASE): L = [\p{L}], N = [\p{N}],
    # O = [^\s\p{L}\p{N}], S = \s (collapsed by whitespace_clean), X = none
    # (skipped by findall). A '+' marks str.isspace() (removed by strip()).
    regex = import_regex()
    parts = [("L", regex.compile(r"[\p{L}]", regex.IGNORECASE)),
             ("N", regex.compile(r"[\p{N}]", regex.IGNORECASE)),
             ("O", regex.compile(r"[^\s\p{L}\p{N}]", regex.IGNORECASE)),
             ("S", regex.compile(r"\s"))]
    run_start, run_class, prev = None, None, None
    for cp in code_points():
        ch = chr(cp)
        cls = next((name for name, pat in parts if pat.match(ch)), "X")
        if ch.isspace():
            cls += "+"
        if cls != run_class or cp != prev + 1:
            if run_class is not None:
                print("%X %X %s" % (run_start, prev, run_class))
            run_start, run_class = cp, cls
        prev = cp
    print("%X %X %s" % (run_start, prev, run_class))


def bytes_to_unicode():
    # GPT-2/CLIP: printable bytes stand for themselves, the others for 256+n.
    printable = (list(range(ord("!"), ord("~") + 1)) + list(range(0xA1, 0xAC + 1)) +
                 list(range(0xAE, 0xFF + 1)))
    table, extra = {}, 0
    for b in range(256):
        if b in printable:
            table[b] = chr(b)
        else:
            table[b] = chr(256 + extra)
            extra += 1
    order = printable + [b for b in range(256) if b not in printable]
    return table, [table[b] for b in order]


class ClipReference:
    def __init__(self, vocab_path, regex):
        lines = gzip.open(vocab_path).read().decode("utf-8").split("\n")
        merges = [tuple(line.split()) for line in lines[1:49152 - 256 - 2 + 1]]
        self.byte_symbol, symbols = bytes_to_unicode()
        vocab = symbols + [s + "</w>" for s in symbols] + ["".join(m) for m in merges]
        vocab += ["<|startoftext|>", "<|endoftext|>"]
        self.ids = {tok: i for i, tok in enumerate(vocab)}
        self.rank = {m: r for r, m in enumerate(merges)}
        self.regex = regex
        self.pattern = regex.compile(PATTERN, regex.IGNORECASE)

    def bpe(self, token):
        if token in ("<|startoftext|>", "<|endoftext|>"):
            return [token]
        word = list(token[:-1]) + [token[-1] + "</w>"]
        while len(word) > 1:
            ranked = [(self.rank[p], p) for p in zip(word, word[1:]) if p in self.rank]
            if not ranked:
                break
            first, second = min(ranked)[1]
            merged, i = [], 0
            while i < len(word):
                if i + 1 < len(word) and word[i] == first and word[i + 1] == second:
                    merged.append(first + second)
                    i += 2
                else:
                    merged.append(word[i])
                    i += 1
            word = merged
        return word

    def encode(self, text):
        text = html.unescape(html.unescape(text)).strip()          # basic_clean
        text = self.regex.sub(r"\s+", " ", text).strip()           # whitespace_clean
        text = text.lower()
        ids = []
        for piece in self.pattern.findall(text):
            token = "".join(self.byte_symbol[b] for b in piece.encode("utf-8"))
            ids.extend(self.ids[sym] for sym in self.bpe(token))
        return ids


# Pools of characters for the random strings: ranges (first, last) per script,
# with upper and lower case, combining marks, symbols and the characters that
# CLIP's rules treat specially.
RANGES = {
    "ascii": [(0x41, 0x5A), (0x61, 0x7A), (0x30, 0x39)],
    "punct": [(0x21, 0x25), (0x27, 0x2F), (0x3A, 0x40), (0x5B, 0x60), (0x7B, 0x7E)],
    "latin": [(0xC0, 0x24F), (0x1E00, 0x1EFF), (0x2C60, 0x2C7F), (0xA720, 0xA7FF), (0xAB30, 0xAB6F)],
    "latin1": [(0xA1, 0xFF)],
    "ipa": [(0x250, 0x2FF)],
    "marks": [(0x300, 0x36F), (0x1AB0, 0x1AFF), (0x20D0, 0x20FF)],
    "greek": [(0x370, 0x3FF), (0x1F00, 0x1FFF)],
    "cyrillic": [(0x400, 0x52F), (0x2DE0, 0x2DFF), (0xA640, 0xA69F), (0x1C80, 0x1C8F)],
    "armenian": [(0x531, 0x58F)],
    "georgian": [(0x10A0, 0x10FF), (0x1C90, 0x1CBF), (0x2D00, 0x2D2F)],
    "cherokee": [(0x13A0, 0x13FF), (0xAB70, 0xABBF)],
    "glagolitic": [(0x2C00, 0x2C5F), (0x2C80, 0x2CFF)],
    "semitic": [(0x590, 0x5FF), (0x600, 0x6FF)],
    "indic": [(0x900, 0x97F), (0xE00, 0xE7F), (0xE80, 0xEFF), (0xB80, 0xBFF)],
    "cjk": [(0x3040, 0x30FF), (0x4E00, 0x4EFF), (0xAC00, 0xACFF), (0x3000, 0x303F)],
    "fullwidth": [(0xFF01, 0xFF5E), (0xFF61, 0xFFEE)],
    "symbols": [(0x2000, 0x206F), (0x2070, 0x209F), (0x20A0, 0x20C0), (0x2100, 0x218F),
                (0x2190, 0x22FF), (0x2460, 0x24FF), (0x2600, 0x26FF), (0xFE00, 0xFE0F)],
    "astral": [(0x10400, 0x1044F), (0x104B0, 0x104FF), (0x10C80, 0x10CFF), (0x118A0, 0x118FF),
               (0x16E40, 0x16E9F), (0x1D400, 0x1D4FF), (0x1D7CE, 0x1D7FF), (0x1E900, 0x1E95F),
               (0x1F300, 0x1F64F), (0x20000, 0x200FF), (0xE0020, 0xE007F), (0xF0000, 0xF00FF)],
}
SPECIAL = ["\u0130", "\u0131", "\u03a3", "\u03c2", "\u017f", "\u0345", "\u0307", "\u02b0",
           "\u1e9e", "\u00df", "\u01c5", "\u0149", "\u212a", "\u2126", "\u2160", "\u24b6",
           "\u20ac", "\u2615", "\u00b2", "\u00bd", "\u180e", "\u200d", "'", ".", ":"]
FRAGMENTS = ["'s", "'S", "'t", "'re", "'VE", "'m", "'LL", "'d", "'\u017f", "'\u017ftar",
             "<|startoftext|>", "<|endoftext|>", "<|ENDOFTEXT|>", "<|\u017ftartoftext|>",
             "\u03a3\u038a\u03a3\u03a5\u03a6\u039f\u03a3", "\u039f\u0394\u03a5\u03a3\u03a3\u0395\u03a5\u03a3.",
             "\u0391\u03a3'\u03a3", "\u03a3.\u03a3", "\u0391\u03a3\u02b0", "\u0391\u0345\u03a3",
             "\u0130stanbul", "D\u0130YARBAKIR", "\uff26\uff55\uff4c\uff4c", "a\u0301\u0301",
             "\U0001f600\U0001f3fd", "x\u20acy", "\u2615\u2615", "ab12cd"]
SPACES = [" ", " ", " ", "\t", "\n", "\x0b", "\x0c", "\r", "\x1c", "\x1d", "\x1e", "\x1f", "\x85",
          "\xa0", "\u1680", "\u2000", "\u2009", "\u2028", "\u2029", "\u202f", "\u205f", "\u3000"]


def assigned(cp):
    # Code points unassigned in Python's Unicode version are left out: ICU
    # (and `regex`) may know a newer version.
    return unicodedata.category(chr(cp)) not in ("Cn", "Cs")


def random_char(rng, pools):
    if rng.random() < 0.08:
        return rng.choice(SPECIAL)
    while True:
        first, last = rng.choice(RANGES[rng.choice(pools)])
        cp = rng.randint(first, last)
        if assigned(cp) and cp != ord("&"):  # html.unescape entities are out of scope
            return chr(cp)


def random_string(rng):
    names = sorted(RANGES)
    pools = [rng.choice(names) for _ in range(rng.randint(1, 3))] + ["ascii"]
    parts = [rng.choice(SPACES)] if rng.random() < 0.2 else []
    for n in range(rng.randint(1, 10)):
        if n:
            parts.append("".join(rng.choice(SPACES) for _ in range(rng.choice([1, 1, 1, 2, 3]))))
        if rng.random() < 0.12:
            parts.append(rng.choice(FRAGMENTS))
        else:
            parts.append("".join(random_char(rng, pools) for _ in range(rng.randint(1, 9))))
        if rng.random() < 0.1:
            parts.append(rng.choice(FRAGMENTS))
    if rng.random() < 0.2:
        parts.append(rng.choice(SPACES))
    return "".join(parts)


def cmd_encode(args):
    regex = import_regex()
    vocab, seed, count, texts = args[0], 16, 300, []
    rest = args[1:]
    while rest:
        if rest[0] == "--seed":
            seed, rest = int(rest[1]), rest[2:]
        elif rest[0] == "--count":
            count, rest = int(rest[1]), rest[2:]
        else:
            texts.append(rest[0])
            rest = rest[1:]
    ref = ClipReference(vocab, regex)
    if not texts:
        rng = random.Random(seed)
        texts = [random_string(rng) for _ in range(count)]
    for text in texts:
        print("%s\t%s" % (text.encode("utf-8").hex(), " ".join(str(i) for i in ref.encode(text))))


def main(argv):
    if len(argv) >= 2 and argv[1] == "lower":
        cmd_lower()
    elif len(argv) >= 2 and argv[1] == "classes":
        cmd_classes()
    elif len(argv) >= 3 and argv[1] == "encode":
        cmd_encode(argv[2:])
    else:
        sys.stderr.write(__doc__)
        return 2
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
