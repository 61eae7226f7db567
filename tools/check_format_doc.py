#!/usr/bin/env python3
"""Fails when docs/FORMAT.md states a constant or rule that differs from the code (issue #14).

Usage: check_format_doc.py [SOURCE_DIR]   (default: the repository this script is in)

What is compared:
* Constants. Every constexpr of lib/format.h, the format limits and version of lib/hdmc.h
  (HDMC_FORMAT_VERSION, HDMC_MAX_*, HDMC_DECODER_MAX_LIVE), the range coder's kBottom and kMask
  (lib/rangecoder.h), kMaxExpGolombPrefix (lib/golomb.h) and kMaxQuantizationIndex
  (lib/quantizer.h) must each be stated in FORMAT.md, and every statement must equal the code.
  A statement is either inline, `` `kName` = value `` (value: a number such as 40, 0x3f, 2²⁴,
  2^56 − 1, a quoted string, or a parenthesised list), or a table row whose cell is exactly
  `` `kName` `` keyed by the row's first cell (column "value"/"method": the value itself;
  "bit": 1 << bit; "bits" a–b: the shift a). Constants of other lib files (stream.cpp's packet
  constants, conceal.h) are checked where FORMAT.md states them. A backticked kName that no
  source defines fails too (a renamed or removed constant).
* Rules derived from them: the header table's fields are contiguous and end at kHeaderBytes,
  its CRC covers bytes 0 … kHeaderBytes − 5; the version table lists exactly the kVersionN of
  format.h, the title names the newest, and HDMC_FORMAT_VERSION is the newest; kFlagsKnown /
  kFlagsKnownV3 are the OR of the flag rows valid in versions 1–2 / 3; the payload bit fields
  fit the flags byte
  (kMaxStepCode = 2^(8 − kPayloadStepShift) − 1, kMaxGolombK fits); kStepScale[i] is 2^(i/4)
  rounded to binary64; the magic's hex bytes; the context-table sizes and the numbers the
  pseudo-code uses (unary[28][8], min(m, 7), e = m − 23, e = n − 63, ctx = 4 · spatial, the
  spatial-class table's rows); the range split (reciprocal, high 64 bits) as the code computes
  it; and the rescale threshold the code compares with (its literal) equals kRescaleLimit.

Exit status 0 when everything agrees, 1 with one line per disagreement otherwise.
"""
import ast
import decimal
import os
import re
import sys

SUPER = str.maketrans("⁰¹²³⁴⁵⁶⁷⁸⁹", "0123456789")


class Checker:
    def __init__(self):
        self.failures = []
        self.checks = 0

    def check(self, ok, message):
        self.checks += 1
        if not ok:
            self.failures.append(message)
        return ok


# ---------------------------------------------------------------------------------------------
# C++ sources


def strip_comments(text):
    text = re.sub(r"/\*.*?\*/", " ", text, flags=re.S)
    return re.sub(r"//[^\n]*", "", text)


def eval_cpp_expr(expr, known):
    """Value of a constexpr initializer: integers (suffixes, casts, shifts), floats, char
    literals, names of constants parsed before, and brace lists."""
    expr = expr.strip()
    if expr.startswith("{") and expr.endswith("}"):
        return [eval_cpp_expr(x, known) for x in split_top(expr[1:-1])]
    m = re.fullmatch(r"'(.)'", expr)
    if m:
        return ord(m.group(1))
    e = re.sub(r"\b(?:u?int\d+_t|unsigned|size_t|double|uint8_t)\s*\(", "(", expr)
    e = re.sub(r"\b(0x[0-9a-fA-F]+|\d+)(?:[uU][lL]{0,2}|[lL]{1,2}[uU]?)\b", r"\1", e)
    e = re.sub(r"\b(?:format::)", "", e)
    tree = ast.parse(e, mode="eval")

    def ev(n):
        if isinstance(n, ast.Expression):
            return ev(n.body)
        if isinstance(n, ast.Constant) and isinstance(n.value, (int, float)):
            return n.value
        if isinstance(n, ast.Name) and n.id in known:
            return known[n.id]
        if isinstance(n, ast.UnaryOp) and isinstance(n.op, (ast.USub, ast.UAdd, ast.Invert)):
            v = ev(n.operand)
            return -v if isinstance(n.op, ast.USub) else (v if isinstance(n.op, ast.UAdd) else ~v)
        if isinstance(n, ast.BinOp):
            a, b = ev(n.left), ev(n.right)
            ops = {ast.Add: lambda: a + b, ast.Sub: lambda: a - b, ast.Mult: lambda: a * b,
                   ast.LShift: lambda: a << b, ast.RShift: lambda: a >> b,
                   ast.BitOr: lambda: a | b, ast.BitAnd: lambda: a & b,
                   ast.FloorDiv: lambda: a // b, ast.Div: lambda: a // b if isinstance(a, int)
                   and isinstance(b, int) else a / b}
            for t, f in ops.items():
                if isinstance(n.op, t):
                    return f()
        raise ValueError("cannot evaluate %r" % expr)

    return ev(tree)


def split_top(s):
    parts, depth, cur = [], 0, ""
    for ch in s:
        if ch in "({[":
            depth += 1
        elif ch in ")}]":
            depth -= 1
        if ch == "," and depth == 0:
            parts.append(cur)
            cur = ""
        else:
            cur += ch
    if cur.strip():
        parts.append(cur)
    return parts


def parse_constexprs(path, c):
    """name -> value for every `constexpr TYPE a = x, b[2] = {..};` in a file. A name defined
    twice (the range coder's classes each define kBottom) must have one value."""
    text = strip_comments(open(path, encoding="utf-8").read())
    out = {}
    for m in re.finditer(r"\b(?:static\s+)?constexpr\s+[\w:]+(?:\s*\*)?\s+(.*?);", text, re.S):
        body = m.group(1)
        for decl in split_top(body):
            d = re.fullmatch(r"\s*(\w+)\s*(?:\[\s*\w*\s*\])?\s*=\s*(.*)", decl, re.S)
            if not d:
                continue
            name, init = d.group(1), d.group(2)
            try:
                value = eval_cpp_expr(init, out)
            except (ValueError, SyntaxError):
                continue  # not a plain constant (a function call, a table pointer)
            if name in out and out[name] != value:
                c.check(False, "%s: %s is defined twice with different values (%r, %r)"
                        % (path, name, out[name], value))
            out[name] = value
    return out


def parse_defines(path, names):
    text = strip_comments(open(path, encoding="utf-8").read())
    out = {}
    for name in names:
        m = re.search(r"#define\s+%s\s+(.+)" % name, text)
        if m:
            out[name] = eval_cpp_expr(m.group(1), {})
    return out


# ---------------------------------------------------------------------------------------------
# FORMAT.md

NUM = r"(?:0x[0-9a-fA-F]+|\d+(?:\.\d+)?)(?:[⁰¹²³⁴⁵⁶⁷⁸⁹]+|\^\d+)?"
EXPR = r"%s(?:[ \t]*[−+\-·×*][ \t]*%s)*" % (NUM, NUM)
ANCHOR = re.compile(r"`((?:k[A-Z]\w*)|(?:HDMC_[A-Z0-9_]+))`\s*=\s*(\"[^\"]*\"|\([^)]*\)|%s)" % EXPR)


def eval_doc_number(text):
    """2²⁴, 2^56 − 1, 0x3f, 5 · 3 in the document's notation."""
    powered = re.sub(r"(0x[0-9a-fA-F]+|\d+(?:\.\d+)?)([⁰¹²³⁴⁵⁶⁷⁸⁹]+)",
                     lambda m: "(%s**%s)" % (m.group(1), m.group(2).translate(SUPER)), text)
    powered = powered.replace("−", "-").replace("·", "*").replace("×", "*").replace("^", "**")
    tree = ast.parse(powered.strip(), mode="eval")

    def ev(n):
        if isinstance(n, ast.Expression):
            return ev(n.body)
        if isinstance(n, ast.Constant) and isinstance(n.value, (int, float)):
            return n.value
        if isinstance(n, ast.BinOp):
            a, b = ev(n.left), ev(n.right)
            if isinstance(n.op, ast.Add):
                return a + b
            if isinstance(n.op, ast.Sub):
                return a - b
            if isinstance(n.op, ast.Mult):
                return a * b
            if isinstance(n.op, ast.Pow):
                return a ** b
        raise ValueError("cannot read %r" % text)

    return ev(tree)


def eval_doc_value(text):
    text = text.strip()
    if text.startswith('"'):
        return [ord(ch) for ch in text[1:-1]]
    if text.startswith("("):
        return [float(x) if "." in x else int(x, 0) for x in
                (y.strip() for y in text[1:-1].replace("\n", " ").split(",")) if x]
    return eval_doc_number(text)


def tables(lines):
    """(line number, header cells, rows of cells) for every markdown table."""
    out, i = [], 0
    while i < len(lines):
        separator = i + 1 < len(lines) and re.match(r"\|[-:| ]+\|\s*$", lines[i + 1])
        if lines[i].startswith("|") and separator:
            header = cells(lines[i])
            rows, j = [], i + 2
            while j < len(lines) and lines[j].startswith("|"):
                rows.append(cells(lines[j]))
                j += 1
            out.append((i + 1, header, rows))
            i = j
        else:
            i += 1
    return out


def cells(line):
    parts = re.split(r"(?<!\\)\|", line.strip())
    return [p.strip() for p in parts[1:-1]]


def same(a, b):
    if isinstance(a, list) or isinstance(b, list):
        return isinstance(a, list) and isinstance(b, list) and len(a) == len(b) and all(
            same(x, y) for x, y in zip(a, b))
    return a == b


def main():
    here = os.path.dirname(os.path.abspath(__file__))
    root = sys.argv[1] if len(sys.argv) > 1 else os.path.dirname(here)
    lib = os.path.join(root, "lib")
    doc_path = os.path.join(root, "docs", "FORMAT.md")
    c = Checker()

    fmt = parse_constexprs(os.path.join(lib, "format.h"), c)
    required = dict(fmt)
    hdmc = parse_defines(os.path.join(lib, "hdmc.h"), ["HDMC_FORMAT_VERSION", "HDMC_MAX_VERTICES",
                                                       "HDMC_MAX_FRAMES", "HDMC_MAX_TRIANGLES",
                                                       "HDMC_DECODER_MAX_LIVE"])
    for name in ["HDMC_FORMAT_VERSION", "HDMC_MAX_VERTICES", "HDMC_MAX_FRAMES",
                 "HDMC_MAX_TRIANGLES", "HDMC_DECODER_MAX_LIVE"]:
        c.check(name in hdmc, "lib/hdmc.h: #define %s not found" % name)
    required.update(hdmc)
    rc = parse_constexprs(os.path.join(lib, "rangecoder.h"), c)
    golomb = parse_constexprs(os.path.join(lib, "golomb.h"), c)
    quant = parse_constexprs(os.path.join(lib, "quantizer.h"), c)
    for src, names in ((rc, ["kBottom", "kMask"]), (golomb, ["kMaxExpGolombPrefix"]),
                       (quant, ["kMaxQuantizationIndex"])):
        for n in names:
            if c.check(n in src, "%s not found in lib/" % n):
                required[n] = src[n]
    known = dict(required)
    for extra in ("stream.cpp", "conceal.h"):
        path = os.path.join(lib, extra)
        if os.path.exists(path):
            for k, v in parse_constexprs(path, c).items():
                known.setdefault(k, v)

    doc = open(doc_path, encoding="utf-8").read()
    lines = doc.split("\n")
    stated = {}  # name -> list of (where, value)

    def state(name, value, where):
        stated.setdefault(name, []).append((where, value))

    for m in ANCHOR.finditer(doc):
        line = doc.count("\n", 0, m.start()) + 1
        try:
            value = eval_doc_value(m.group(2))
        except (ValueError, SyntaxError):
            c.check(False, "FORMAT.md:%d: cannot read the value of `%s` = %s"
                    % (line, m.group(1), m.group(2)))
            continue
        state(m.group(1), value, "FORMAT.md:%d" % line)

    all_tables = tables(lines)
    for line, header, rows in all_tables:
        if "constant" not in header:
            continue
        ci = header.index("constant")
        key = header[0]
        for row in rows:
            name_cell = re.fullmatch(r"`(\w+)`", row[ci]) if ci < len(row) else None
            if not name_cell:
                continue
            cell = row[0]
            if key in ("value", "method", "version"):
                value = int(cell)
            elif key == "bit":
                value = 1 << int(cell)
            elif key == "bits":
                r = re.fullmatch(r"(\d+)\s*[–-]\s*(\d+)", cell)
                value = int(r.group(1)) if r else 1 << int(cell)
            else:
                c.check(False, "FORMAT.md:%d: a table with a constant column keyed by %r"
                        % (line, key))
                continue
            state(name_cell.group(1), value, "FORMAT.md:%d (table)" % line)

    for name, where_values in sorted(stated.items()):
        if not c.check(name in known, "%s: `%s` is not a constant of lib/ (renamed or removed?)"
                       % (where_values[0][0], name)):
            continue
        for where, value in where_values:
            code = known[name]
            if isinstance(code, float) and code.is_integer() and isinstance(value, int):
                code = int(code)
            c.check(same(value, code), "%s: FORMAT.md says %s = %r, the code has %r"
                    % (where, name, value, code))
    for name in sorted(required):
        c.check(name in stated, "FORMAT.md does not state %s (= %r): add `%s` = value where the "
                "rule that uses it is described" % (name, required[name], name))

    # Every backticked kName must exist (bare mentions included).
    for m in re.finditer(r"`(k[A-Z]\w*)`", doc):
        c.check(m.group(1) in known, "FORMAT.md:%d: `%s` is not a constant of lib/"
                % (doc.count("\n", 0, m.start()) + 1, m.group(1)))

    rules(c, fmt, hdmc, golomb, doc, all_tables, lib)

    for f in c.failures:
        print("format_doc: " + f)
    if c.failures:
        print("format_doc: %d of %d checks failed (docs/FORMAT.md vs lib/)"
              % (len(c.failures), c.checks))
        return 1
    print("format_doc: %d checks passed (%d constants stated, %d required)"
          % (c.checks, len(stated), len(required)))
    return 0


def find_table(all_tables, first_header, after=None):
    for line, header, rows in all_tables:
        if header and header[0] == first_header:
            if after is None or line > after:
                return line, header, rows
    return None


def probe(c, doc, pattern, expected, what):
    """Every match of pattern (one group, an integer) in FORMAT.md must equal expected, and
    there must be at least one: a rule the document states in its own words."""
    found = re.findall(pattern, doc)
    if not c.check(found, "FORMAT.md no longer states %s (pattern %r): update the document or "
                   "tools/check_format_doc.py" % (what, pattern)):
        return
    for f in found:
        c.check(int(f) == expected,
                "FORMAT.md: %s is %s, the code implies %d" % (what, f, expected))


def rules(c, fmt, hdmc, golomb, doc, all_tables, lib):
    lines = doc.split("\n")
    # Header layout.
    hdr_at = next((i for i, l in enumerate(lines) if l.startswith("## 2. Stream header")), None)
    if c.check(hdr_at is not None, "FORMAT.md: no '## 2. Stream header' section"):
        t = find_table(all_tables, "offset", after=hdr_at)
        if c.check(t is not None, "FORMAT.md: no header table (offset | type | field) in §2"):
            size = {"u8": 1, "u32": 4, "f64": 8, "crc32": 4}
            at = 0
            for row in t[2]:
                typ = row[1]
                m = re.fullmatch(r"(\d+)\s*×\s*(\w+)", typ)
                n = int(m.group(1)) * size.get(m.group(2), 0) if m else size.get(typ, 0)
                c.check(n > 0, "FORMAT.md: header field %s has an unknown type %r" % (row[2], typ))
                c.check(int(row[0]) == at, "FORMAT.md: header field %s at offset %s, expected %d"
                        % (row[2], row[0], at))
                at = int(row[0]) + n
            c.check(at == fmt.get("kHeaderBytes"), "FORMAT.md: the header table ends at %d, "
                    "kHeaderBytes = %r" % (at, fmt.get("kHeaderBytes")))
            last = t[2][-1]
            m = re.search(r"bytes 0 … (\d+)", last[3])
            c.check(m and int(m.group(1)) == fmt["kHeaderBytes"] - 5,
                    "FORMAT.md: header_crc must cover bytes 0 … %d" % (fmt["kHeaderBytes"] - 5))

    # Versions.
    versions = sorted(v for k, v in fmt.items() if re.fullmatch(r"kVersion\d+", k))
    t = find_table(all_tables, "version")
    if c.check(t is not None, "FORMAT.md: no version table"):
        listed = sorted(int(r[0]) for r in t[2])
        c.check(listed == versions, "FORMAT.md: the version table lists %s, format.h defines %s"
                % (listed, versions))
    title = lines[0]
    listed = set(int(x) for x in re.findall(r"\d+", title))
    c.check(listed <= set(versions) and max(versions) in listed,
            "FORMAT.md: the title names versions %s, format.h defines %s (newest %d)"
            % (sorted(listed), versions, max(versions)))
    c.check(hdmc.get("HDMC_FORMAT_VERSION") == max(versions),
            "lib/hdmc.h: HDMC_FORMAT_VERSION = %r is not the newest kVersion (%d)"
            % (hdmc.get("HDMC_FORMAT_VERSION"), max(versions)))

    # Flag masks from the flags table's "since version" column.
    t = next((x for x in all_tables if "since version" in x[1] and x[1][0] == "bit"), None)
    if c.check(t is not None, "FORMAT.md: no flags table (bit | constant | since version …)"):
        si = t[1].index("since version")
        masks = {"kFlagsKnown": 2, "kFlagsKnownV3": 3}
        for name in (k for k in fmt if k.startswith("kFlagsKnown")):
            if not c.check(name in masks, "tools/check_format_doc.py: unknown flag mask %s (say "
                           "which version it is for)" % name):
                continue
            mask = 0
            for row in t[2]:
                if int(re.match(r"\d+", row[si]).group()) <= masks[name]:
                    mask |= 1 << int(row[0])
            c.check(mask == fmt[name], "FORMAT.md: the flag rows of versions ≤ %d give 0x%02x, "
                    "%s = 0x%02x" % (masks[name], mask, name, fmt[name]))
        for row in t[2]:
            c.check(int(row[0]) < 8, "FORMAT.md: flag bit %s does not fit the flags byte" % row[0])

    # Payload flags byte.
    for shift in ("kPayloadKShift", "kPayloadStepShift"):
        c.check((1 << fmt[shift]) > max(fmt["kPayloadRaw"], fmt["kPayloadNonzero"]),
                "format.h: %s overlaps the raw/nonzero bits" % shift)
    c.check(fmt["kMaxStepCode"] == 2 ** (8 - fmt["kPayloadStepShift"]) - 1,
            "format.h: kMaxStepCode = %d is not the largest %d-bit code"
            % (fmt["kMaxStepCode"], 8 - fmt["kPayloadStepShift"]))
    c.check(fmt["kMaxGolombK"] <= 2 ** (8 - fmt["kPayloadKShift"]) - 1,
            "format.h: kMaxGolombK does not fit bits %d–7" % fmt["kPayloadKShift"])
    probe(c, doc, r"capped at (\d+)", fmt["kMaxGolombK"], "the cap of k")

    # Step scales: 2^(i/4) rounded to binary64.
    decimal.getcontext().prec = 50
    for i, s in enumerate(fmt["kStepScale"]):
        exact = decimal.Decimal(2) ** (decimal.Decimal(i) / 4)
        c.check(float(exact) == s, "format.h: kStepScale[%d] = %r is not 2^(%d/4) rounded (%r)"
                % (i, s, i, float(exact)))
    c.check(len(fmt["kStepScale"]) == 4, "format.h: kStepScale must have 4 entries (c mod 4)")
    probe(c, doc, r"s\[c mod (\d+)\]", len(fmt["kStepScale"]), "the step-scale period")

    # Magic: the quoted string and its hex bytes.
    m = re.search(r"`kMagic` = \"[^\"]*\" \(([0-9A-Fa-fx ]+)\)", doc)
    if c.check(m, "FORMAT.md: the magic's hex bytes after `kMagic` = \"...\" are missing"):
        c.check([int(x, 16) for x in m.group(1).split()] == fmt["kMagic"],
                "FORMAT.md: the magic's hex bytes %s differ from kMagic" % m.group(1))

    # Context coding: model array sizes and the numbers of the pseudo-code.
    ctx = fmt["kContextSpatialClasses"] * fmt["kContextAxisClasses"]
    probe(c, doc, r"unary\[(\d+)\]\[\d+\]", ctx, "the number of unary contexts")
    probe(c, doc, r"unary\[\d+\]\[(\d+)\]", fmt["kContextPositions"], "the unary positions")
    probe(c, doc, r"min\([jm], (\d+)\)", fmt["kContextPositions"] - 1, "the last unary position")
    probe(c, doc, r"e = m − (\d+)", fmt["kContextEscape"] - 1, "the context escape offset")
    probe(c, doc, r"m = (\d+) \+ e", fmt["kContextEscape"] - 1, "the context escape offset")
    probe(c, doc, r"while m < (\d+)", fmt["kContextEscape"], "the context escape")
    probe(c, doc, r"ctx = (\d+) · spatial", fmt["kContextAxisClasses"], "the axis classes")
    probe(c, doc, r"sctx_base = (\d+) · z", 3 * 3, "the sign context stride of z")
    probe(c, doc, r"z = 0, 1, 2, 3, (\d+) for", 5 - 1, "the neighbour sign classes")
    c.check(fmt["kSignContexts"] == 5 * 3 * 3, "format.h: kSignContexts is not 5 · 3 · 3")
    t = find_table(all_tables, "spatial class")
    if c.check(t is not None, "FORMAT.md: no spatial class table"):
        classes = sorted(int(r[0]) for r in t[2])
        c.check(classes == list(range(fmt["kContextSpatialClasses"])),
                "FORMAT.md: the spatial classes %s are not 0 … kContextSpatialClasses − 1"
                % classes)

    # Golomb-Rice escape.
    probe(c, doc, r"e = n − (\d+)", fmt["kUnaryEscape"] - 1, "the unary escape offset")
    probe(c, doc, r"n = (\d+) \+ e", fmt["kUnaryEscape"] - 1, "the unary escape offset")
    probe(c, doc, r"if n == (\d+)", fmt["kUnaryEscape"], "the unary escape")
    probe(c, doc, r"otherwise (\d+) ones\s+\(\*\*no\*\*", fmt["kUnaryEscape"], "the unary escape")

    # Traversal candidates and Exp-Golomb sets.
    probe(c, doc, r"at most 2R = (\d+) entries", 2 * fmt["kTraversalRecent"], "the candidate count")
    probe(c, doc, r"(\d+)\s+binary models `prefix\[0", golomb["kMaxExpGolombPrefix"] + 1,
          "the Exp-Golomb prefix models")
    probe(c, doc, r"(\d+) binary models `suffix\[0", golomb["kMaxExpGolombPrefix"],
          "the Exp-Golomb suffix models")

    # Range coder: the split and the rescale threshold, as the code computes them.
    rch = strip_comments(open(os.path.join(lib, "rangecoder.h"), encoding="utf-8").read())
    rcc = strip_comments(open(os.path.join(lib, "rangecoder.cpp"), encoding="utf-8").read())
    c.check(re.search(r"\(unsigned __int128\)\s*range\s*\*\s*reciprocal\(total\)\s*>>\s*64", rch)
            and re.search(r"~uint64_t\(0\)\s*/\s*t", rcc) and
            re.search(r"~uint64_t\(0\)\s*/\s*total", rch),
            "lib/rangecoder: the split is no longer range · ⌊(2^64 − 1)/T⌋ >> 64 (update "
            "FORMAT.md §6 and this check)")
    c.check("⌊ range · ⌊(2^64 − 1) / T⌋ / 2^64 ⌋" in doc,
            "FORMAT.md §6: the split ⌊ range · ⌊(2^64 − 1) / T⌋ / 2^64 ⌋ is not stated")
    limits = set(int(x, 0) for x in re.findall(r"c[012]\s*>=\s*(0x[0-9a-fA-F]+|\d+)", rch))
    c.check(limits == {fmt["kRescaleLimit"]}, "lib/rangecoder.h rescales at %s, kRescaleLimit = %d"
            % (sorted(limits), fmt["kRescaleLimit"]))
    ctxc = strip_comments(open(os.path.join(lib, "contexts.cpp"), encoding="utf-8").read())
    limits = set(int(x, 0) for x in re.findall(r">=\s*(0xffff|\d{5,})\b", ctxc))
    c.check(limits <= {fmt["kRescaleLimit"]}, "lib/contexts.cpp rescales at %s, kRescaleLimit = %d"
            % (sorted(limits), fmt["kRescaleLimit"]))
    probe(c, doc, r"repeat (\d+) times: code = code · 2\^8", 7, "the decoder's initial bytes")
    c.check(re.search(r"for \(int i = 0; i < 7; \+\+i\)\s*code_ = \(code_ << 8\)", rch),
            "lib/rangecoder.h: the decoder no longer starts with 7 bytes (FORMAT.md §6)")


if __name__ == "__main__":
    sys.exit(main())
