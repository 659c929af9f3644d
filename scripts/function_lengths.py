#!/usr/bin/env python3
"""Lists every function in the C++ sources longer than N lines (issue 16: short functions).

    scripts/function_lengths.py [N] [PATH ...]

N defaults to 80; PATHs (files or folders) default to src/ and pipeline/ of the project, whose
*.cpp files are scanned. A function's length counts the lines from its signature to its closing
brace, both included; lambdas and local classes count toward the function that holds them.
Prints `file:line: name: L lines`, longest first, and exits 1 when it printed anything.

The scan is a brace matcher, not a C++ parser: it blanks out comments, string and character
literals (raw strings too) and preprocessor lines, then walks the braces. A block at namespace
or class scope is a function body when the text before it (since the last ';', '{' or '}')
has a parameter list: `name(...)` followed by nothing but qualifiers, a trailing return type
or a constructor's member-initialiser list.
"""
import pathlib
import re
import sys

ROOT = pathlib.Path(__file__).resolve().parent.parent
DEFAULT_PATHS = [ROOT / "src", ROOT / "pipeline"]


def blank_out(text):
    """The text with comments, literals and preprocessor lines replaced by spaces (newlines
    kept, so offsets and line numbers stay those of the file)."""
    out = list(text)
    i, n = 0, len(text)

    def blank(a, b):
        for k in range(a, b):
            if out[k] != "\n":
                out[k] = " "

    at_line_start = True
    while i < n:
        c = text[i]
        if c == "\n":
            at_line_start = True
            i += 1
            continue
        if c in " \t\r\f\v":
            i += 1
            continue
        if at_line_start and c == "#":  # a directive, with its backslash continuations
            j = i
            while j < n and text[j] != "\n":
                if text.startswith("//", j) or text.startswith("/*", j):
                    break  # the comment branch below blanks it
                j += 2 if text[j] == "\\" else 1
            blank(i, j)
            i = j
            continue
        at_line_start = False
        if text.startswith("//", i):
            j = text.find("\n", i)
            j = n if j < 0 else j
            blank(i, j)
            i = j
        elif text.startswith("/*", i):
            j = text.find("*/", i + 2)
            j = n if j < 0 else j + 2
            blank(i, j)
            i = j
        elif c == '"':
            start = i
            m = re.match(r'R"([^()\\ \t\n]{0,16})\(', text[i - 1 : i + 20]) if i > 0 else None
            if m and text[i - 1] == "R":  # raw string: R"delim( ... )delim"
                end = text.find(")" + m.group(1) + '"', i)
                j = n if end < 0 else end + len(m.group(1)) + 2
            else:
                j = i + 1
                while j < n and text[j] != '"' and text[j] != "\n":
                    j += 2 if text[j] == "\\" else 1
                j += 1
            blank(start, min(j, n))
            i = j
        elif c == "'":
            # A digit separator (1'000'000) when the token it sits in starts with a digit.
            k = i - 1
            while k >= 0 and (text[k].isalnum() or text[k] in "_'."):
                k -= 1
            if k + 1 < i and text[k + 1].isdigit():
                i += 1
                continue
            j = i + 1
            while j < n and text[j] != "'" and text[j] != "\n":
                j += 2 if text[j] == "\\" else 1
            blank(i, min(j + 1, n))
            i = j + 1
        else:
            i += 1
    return "".join(out)


QUALIFIERS = {"const", "noexcept", "override", "final", "mutable", "volatile", "constexpr",
              "try", "&", "&&"}


def match_close(code, open_index, pairs={"(": ")", "[": "]", "{": "}"}):
    """Index of the bracket closing the one at open_index (or len(code))."""
    stack = []
    for k in range(open_index, len(code)):
        ch = code[k]
        if ch in pairs:
            stack.append(pairs[ch])
        elif stack and ch == stack[-1]:
            stack.pop()
            if not stack:
                return k
    return len(code)


def classify(header):
    """'namespace', 'class', 'function' (with its name) or 'other' for the text before a '{'."""
    h = header.strip()
    words = re.findall(r"[A-Za-z_]\w*", h)
    if not h:
        return "other", None
    if words and words[0] in ("namespace", "extern") and "(" not in h:
        return "namespace", None
    if re.search(r"\b(class|struct|union)\b", h) and "(" not in h and "=" not in h:
        return "class", None
    if re.search(r"\benum\b", h):
        return "other", None
    # The first '(' outside template brackets that follows a name and is followed by nothing
    # but a function's tail: the parameter list (a macro call before it is passed over).
    depth_angle = 0
    k = 0
    while k < len(h):
        ch = h[k]
        before = h[:k].rstrip()
        if re.search(r"\boperator$", before) and not ch.isalpha():  # an operator's name
            m = re.match(r"\(\)|\[\]|[-<>=!+*/%^&|~,]+", h[k:])
            k += m.end() if m else 1
            continue
        if ch == "<":
            depth_angle += 1
        elif ch == ">" and depth_angle:
            depth_angle -= 1
        elif ch == "=" and depth_angle == 0:
            return "other", None  # an initialiser (a lambda held in a variable included)
        elif ch == "(" and depth_angle == 0:
            close = match_close(h, k)
            m = re.search(r"((?:[A-Za-z_~]\w*\s*::\s*)*(?:operator\s*\S+?|~?[A-Za-z_]\w*))$", before)
            if m and not re.fullmatch(
                    r"(if|for|while|switch|return|sizeof|decltype|alignof|catch)", m.group(1)) \
                    and rest_is_function_tail(h[close + 1 :].strip()):
                return "function", re.sub(r"\s+", "", m.group(1))
            k = close
        k += 1
    return "other", None


def rest_is_function_tail(rest):
    """Whether what follows a parameter list can precede a function body."""
    while rest:
        m = re.match(r"([A-Za-z_]\w*|&&|&)\s*", rest)
        if m and m.group(1) in QUALIFIERS:
            rest = rest[m.end() :]
            if rest.startswith("("):  # noexcept(...)
                rest = rest[match_close(rest, 0) + 1 :].lstrip()
            continue
        if rest.startswith("->"):  # trailing return type
            return True
        if rest.startswith(":") and not rest.startswith("::"):  # member-initialiser list
            return True
        if rest.startswith("requires"):
            return True
        return False
    return True


def functions(code):
    """(name, first line, last line) of each function body in blanked-out code."""
    found = []
    line_of = []
    line = 1
    for ch in code:
        line_of.append(line)
        if ch == "\n":
            line += 1

    def scan(begin, end):  # a namespace or class body: code[begin:end]
        header_start = begin
        k = begin
        while k < end:
            ch = code[k]
            if ch in ";}":
                header_start = k + 1
            elif ch == "(":
                k = match_close(code, k)  # default arguments may hold braces
                continue
            elif ch == "{":
                kind, name = classify(code[header_start:k])
                close = match_close(code, k)
                if kind == "function" and re.search(r"\)\s*:(?!:)", code[header_start:k]):
                    # A constructor's initialiser list: x_{a} braces until the body's '{'.
                    while kind == "function" and re.search(r"[\w>]\s*$", code[header_start:k]) \
                            and not re.search(r"\b(const|noexcept|override|final|try)\s*$",
                                              code[header_start:k]):
                        k = close + 1
                        while k < end and code[k] != "{":
                            k += 1
                        if k >= end:
                            break
                        close = match_close(code, k)
                if kind in ("namespace", "class"):
                    scan(k + 1, close)
                elif kind == "function":
                    first = header_start
                    while True:  # past blanks and macro calls (MACRO(x) without a ';')
                        while first < k and code[first].isspace():
                            first += 1
                        m = re.match(r"[A-Z_][A-Z0-9_]*\s*\(", code[first:k])
                        if not m:
                            break
                        first = match_close(code, first + m.end() - 1) + 1
                    found.append((name, line_of[first], line_of[min(close, len(code) - 1)]))
                k = close + 1
                header_start = k
                continue
            k += 1

    scan(0, len(code))
    return found


def sources(paths):
    for p in paths:
        p = pathlib.Path(p)
        if p.is_dir():
            yield from sorted(p.rglob("*.cpp"))
        else:
            yield p


def main(argv):
    limit = 80
    if argv and argv[0].isdigit():
        limit = int(argv[0])
        argv = argv[1:]
    long_ones = []
    for path in sources(argv or DEFAULT_PATHS):
        code = blank_out(path.read_text(encoding="utf-8", errors="replace"))
        for name, first, last in functions(code):
            length = last - first + 1
            if length > limit:
                try:
                    shown = path.resolve().relative_to(ROOT)
                except ValueError:
                    shown = path
                long_ones.append((length, str(shown), first, name))
    long_ones.sort(key=lambda f: (-f[0], f[1], f[2]))
    for length, shown, first, name in long_ones:
        print(f"{shown}:{first}: {name}: {length} lines")
    return 1 if long_ones else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
