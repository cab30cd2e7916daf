#!/usr/bin/env python3
"""The size rule of docs/architecture.md: no function over 80 lines and no file over 400 lines in
the libraries and the component mains, unless a comment at the top of the file says why.

  check_sizes.py check SOURCE_ROOT     every *.cpp/*.hpp/*.h under FOLDERS is within its size
  check_sizes.py self-test             the check catches a planted over-long function and file

A file counts its lines. A function is a `{` at namespace or class scope that follows a `)`
(optionally `const`, `noexcept`, `override`, `final`, `&`, `-> T`, or after a constructor's
initializer list); its length runs from the first line of its declaration (template and return
type included) to its closing brace. Braces in comments, string and character literals (raw
strings included) and preprocessor lines are skipped; control statements and lambdas inside a
function are part of that function, not functions of their own.

Exemption: a file whose first 15 lines hold a comment with `size-exempt:` followed by a reason
(e.g. `// size-exempt: one table of 600 generated constants`) is not checked at all. There
should be few or none: a long function is split into named stages, a long file by
responsibility.

Exit 1 listing each violation (file:line, name, length), exit 0 with a count summary.
"""
import os
import re
import sys
import tempfile

MAX_FUNCTION_LINES = 80
MAX_FILE_LINES = 400
EXEMPT_HEAD_LINES = 15
# folders (relative to the source root; `*` = every component) whose sources the rule covers:
# the libraries (floors 1 and 2 of docs/architecture.md) and the mains and tools (floor 3).
FOLDERS = (
    "components/core",
    "components/*/src",
    "components/*/include",
    "components/*/app",
    "components/*/node",
    "components/*/tools",
    "sim/src",
    "sim/include",
    "sim/app",
)
EXTENSIONS = (".cpp", ".hpp", ".h")
EXEMPT = re.compile(r"(//|/\*|\*).*size-exempt:\s*\S")
QUALIFIER = re.compile(r"\s*(const|noexcept|override|final|volatile|mutable|&&|&|try)\s*$")
ACCESS = re.compile(r"\b(public|private|protected)\s*:(?!:)")
TYPE_KEYWORD = re.compile(r"\b(class|struct|union|enum)\b")
NAME = re.compile(r"(~?[A-Za-z_]\w*(?:\s*::\s*~?[A-Za-z_]\w*)*(?:\s*<[^()]*>)?"
                  r"(?:\s*::\s*(?:operator\s*\S+?|~?[A-Za-z_]\w*))?|operator\s*(?:\(\s*\)|[^\s(]+))\s*$")


def strip_code(text):
    """The text with comments, literals and preprocessor lines blanked (newlines kept)."""
    out, i, n = [], 0, len(text)
    line_start = True
    while i < n:
        c = text[i]
        if line_start and c in " \t":
            out.append(c)
            i += 1
            continue
        if line_start and c == "#":  # a preprocessor line, with its continuations
            while i < n and text[i] != "\n":
                if text[i] == "\\" and i + 1 < n and text[i + 1] == "\n":
                    out.append(" \n")
                    i += 2
                    continue
                out.append(" ")
                i += 1
            continue
        line_start = False
        if c == "\n":
            out.append(c)
            line_start = True
            i += 1
        elif text.startswith("//", i):
            while i < n and text[i] != "\n":
                out.append(" ")
                i += 1
        elif text.startswith("/*", i):
            end = text.find("*/", i + 2)
            end = n if end < 0 else end + 2
            out.append(re.sub(r"[^\n]", " ", text[i:end]))
            i = end
        elif c == "R" and text.startswith('"', i + 1) and (i == 0 or not (text[i - 1].isalnum() or text[i - 1] == "_")
                                                           or text[i - 1] in "uUL8"):
            m = re.match(r'R"([^()\\\s]{0,16})\(', text[i:])
            if not m:
                out.append(c)
                i += 1
                continue
            close = ")" + m.group(1) + '"'
            end = text.find(close, i + m.end())
            end = n if end < 0 else end + len(close)
            out.append('""' + re.sub(r"[^\n]", " ", text[i + 2:end]))
            i = end
        elif c in "\"'":
            if c == "'" and re.search(r"\b\d[\w']*$", text[max(0, i - 40):i]):  # a digit separator: 1'000
                out.append(" ")
                i += 1
                continue
            j = i + 1
            while j < n and text[j] != c and text[j] != "\n":
                j += 2 if text[j] == "\\" else 1
            out.append(c + " " * (min(j, n) - i - 1) + (c if j < n and text[j] == c else ""))
            i = j + 1 if j < n and text[j] == c else j
        else:
            out.append(c)
            i += 1
    return "".join(out)


def strip_signature_tail(head):
    """The head without its trailing qualifiers and trailing return type; None if not `...)`."""
    s = head.rstrip()
    # a trailing return type: the last top-level `->` after the parameter list
    depth, arrow = 0, None
    for k in range(len(s) - 1, 0, -1):
        ch = s[k]
        if ch in ")]>" and not (ch == ">" and s[k - 1] == "-"):
            depth += 1
        elif ch in "([<":
            depth -= 1
        elif ch == ">" and s[k - 1] == "-" and depth == 0:
            arrow = k - 1
            break
    if arrow is not None and ")" in s[:arrow]:
        s = s[:arrow].rstrip()
    while True:
        if s.endswith(")") and re.search(r"\bnoexcept\s*\($", s[:matching_open(s, len(s) - 1)]):
            s = s[:matching_open(s, len(s) - 1)].rstrip()
            continue
        m = QUALIFIER.search(s)
        if m and not s.endswith(")"):
            s = s[:m.start()].rstrip()
            continue
        break
    return s if s.endswith(")") else None


def matching_open(s, close):
    depth = 0
    for k in range(close, -1, -1):
        if s[k] == ")":
            depth += 1
        elif s[k] == "(":
            depth -= 1
            if depth == 0:
                return k
    return 0


def function_name(sig):
    """The name before the parameter list of a signature that ends in `)`."""
    before = sig[:matching_open(sig, len(sig) - 1)].rstrip()
    m = NAME.search(before)
    if m:
        return re.sub(r"\s+", "", m.group(1))
    m = re.search(r"(\w+)\s*=\s*\[[^\]]*\]\s*$", before)  # a lambda at namespace scope
    return m.group(1) if m else before.split()[-1] if before.split() else "(unnamed)"


def init_list_start(head):
    """Index of a constructor initializer list's `:` (after `)` and qualifiers), or None."""
    depth = 0
    for k, ch in enumerate(head):
        if ch in "([":
            depth += 1
        elif ch in ")]":
            depth -= 1
        elif ch == ":" and depth == 0 and head[k - 1:k] != ":" and head[k + 1:k + 2] != ":":
            before = head[:k]
            if strip_signature_tail(before) is not None:
                return k
    return None


def functions(code):
    """(name, first line, last line) of each function body at namespace or class scope."""
    found = []
    # the stack of open scopes: "ns" (namespace, class, extern block: functions may start here)
    # or "skip" (a function body, an initializer: its contents are not scanned for functions)
    stack = [("ns", None)]
    head_start, k, n = 0, 0, len(code)
    line_of = [0] * (n + 1)
    line = 1
    for idx, ch in enumerate(code):
        line_of[idx] = line
        if ch == "\n":
            line += 1
    line_of[n] = line
    while k < n:
        ch = code[k]
        kind = stack[-1][0]
        if kind == "skip":
            if ch == "{":
                stack.append(("skip", None))
            elif ch == "}":
                _, start = stack.pop()
                if start is not None:
                    found.append((start[0], start[1], line_of[k]))
                if stack[-1][0] == "ns" and start is not None:
                    head_start = k + 1
            k += 1
            continue
        if ch in ";}":
            if ch == "}":
                stack.pop()
                if not stack:
                    stack.append(("ns", None))
            head_start = k + 1
            k += 1
            continue
        if ch != "{":
            k += 1
            continue
        head = code[head_start:k]
        m = None
        for m in ACCESS.finditer(head):
            pass
        offset = m.end() if m else 0
        head = head[offset:]
        flat = " ".join(head.split())
        colon = init_list_start(head)
        if colon is not None:
            prev = head.rstrip()[-1:] if head.strip() else ""
            if prev and (prev.isalnum() or prev in "_>"):  # a member's brace initializer
                k = skip_braces(code, k)
                continue
            sig = strip_signature_tail(head[:colon])
        else:
            sig = strip_signature_tail(head)
        if sig is not None and not re.match(r"\s*(if|for|while|switch|catch)\b", flat):
            first = head_start + offset + (len(head) - len(head.lstrip()))
            stack.append(("skip", (function_name(sig), line_of[first])))
        elif re.search(r'\bnamespace\b|\bextern\s*"', flat) or is_class_head(flat):
            stack.append(("ns", None))
            head_start = k + 1
        else:  # an initializer, an enum's list, a requires clause: not a scope of functions
            k = skip_braces(code, k)
            continue
        k += 1
    return found


def is_class_head(flat):
    """Whether a head opens a class, struct or union (not an enum, not `struct X x = {`)."""
    while True:  # template parameter lists (`typename = void`) are not initializers
        m = re.search(r"<[^<>]*>", flat)
        if not m:
            break
        flat = flat[:m.start()] + flat[m.end():]
    return bool(TYPE_KEYWORD.search(flat)) and "=" not in flat and not re.search(r"\benum\b", flat)


def skip_braces(code, k):
    """Index just past the brace that matches the `{` at k."""
    depth = 0
    while k < len(code):
        if code[k] == "{":
            depth += 1
        elif code[k] == "}":
            depth -= 1
            if depth == 0:
                return k + 1
        k += 1
    return k


def source_files(root):
    for pattern in FOLDERS:
        parent, _, rest = pattern.partition("*")
        bases = ([os.path.join(parent, d) + rest for d in sorted(os.listdir(os.path.join(root, parent)))]
                 if "*" in pattern else [pattern])
        for base in bases:
            full = os.path.join(root, base)
            if not os.path.isdir(full):
                continue
            for dirpath, dirs, files in os.walk(full):
                dirs.sort()
                for f in sorted(files):
                    if f.endswith(EXTENSIONS):
                        yield os.path.join(dirpath, f)


def size_problems(root):
    problems, counts, seen = [], {"files": 0, "functions": 0, "exempt": 0}, set()
    for path in source_files(root):
        if path in seen:  # components/core is also components/*/src and */include
            continue
        seen.add(path)
        rel = os.path.relpath(path, root)
        text = open(path, encoding="utf-8").read()
        lines = text.split("\n")
        if text.endswith("\n"):
            lines.pop()
        if any(EXEMPT.search(l) for l in lines[:EXEMPT_HEAD_LINES]):
            counts["exempt"] += 1
            continue
        counts["files"] += 1
        if len(lines) > MAX_FILE_LINES:
            problems.append(f"{rel}:1: file has {len(lines)} lines (limit {MAX_FILE_LINES})")
        for name, first, last in functions(strip_code(text)):
            counts["functions"] += 1
            length = last - first + 1
            if length > MAX_FUNCTION_LINES:
                problems.append(f"{rel}:{first}: function {name} has {length} lines (limit {MAX_FUNCTION_LINES})")
    return problems, counts


def report(problems, counts):
    for p in problems:
        print("check_sizes.py: " + p, file=sys.stderr)
    if problems:
        print(f"check_sizes.py: FAILED: {len(problems)} size violation(s) (docs/architecture.md: split the "
              f"function into named stages or the file by responsibility)", file=sys.stderr)
        return 1
    print(f"check_sizes.py: {counts['files']} files, {counts['functions']} functions within "
          f"{MAX_FILE_LINES} / {MAX_FUNCTION_LINES} lines ({counts['exempt']} file(s) size-exempt)")
    return 0


def self_test():
    body = "\n".join(f"  total += {i};  // {{ not a brace" for i in range(85))
    long_function = (
        "#include <string>\n#define OPEN {\nnamespace berth::x {\nnamespace {\n"
        "int shortOne(int a) { return a; }\n}  // namespace\n"
        "template <typename T>\nauto longOne(T a) const noexcept -> int {\n  int total = 0;\n"
        f"{body}\n  return total;\n}}\n"
        # a long lambda and long control blocks inside a short-enough function are that function's
        "struct Holder : Base {\n  Holder(int a) : a_{a}, b_(a) {}\n  int a_{0};\n  int b_;\n"
        "  const char* text = R\"(}}}} { )\";\n  void inClass() const override {\n"
        + "\n".join("    if (a_) { b_ = '}'; }" for _ in range(70)) + "\n  }\n};\n"
        "}  // namespace berth::x\n")
    with tempfile.TemporaryDirectory() as tmp:
        for folder in ("components/core/src", "components/mppi/src", "components/mppi/node", "sim/app",
                       "components/mppi/bench"):
            os.makedirs(os.path.join(tmp, folder))
        with open(os.path.join(tmp, "components/mppi/src/long_function.cpp"), "w") as f:
            f.write(long_function)
        with open(os.path.join(tmp, "sim/app/long_file.cpp"), "w") as f:
            f.write("".join(f"int f{i}() {{ return {i}; }}\n" for i in range(401)))
        with open(os.path.join(tmp, "components/mppi/node/exempt.cpp"), "w") as f:
            f.write("// size-exempt: a planted table\n" + "int v = 1;\n" * 500)
        with open(os.path.join(tmp, "components/mppi/bench/not_covered.cpp"), "w") as f:
            f.write("int v = 1;\n" * 500)
        with open(os.path.join(tmp, "components/core/src/fine.hpp"), "w") as f:
            f.write("namespace berth {\nclass A {\n public:\n  int get() const { return 1; }\n};\n}\n")
        problems, counts = size_problems(tmp)
        assert len(problems) == 2, problems
        assert any("long_function.cpp:7: function longOne has 90 lines" in p for p in problems), problems
        assert any("long_file.cpp:1: file has 401 lines" in p for p in problems), problems
        assert counts == {"files": 3, "functions": 406, "exempt": 1}, counts
        # the same function at 80 lines (template line to closing brace) passes
        with open(os.path.join(tmp, "components/mppi/src/long_function.cpp"), "w") as f:
            f.write(long_function.replace(body, "\n".join(f"  total += {i};" for i in range(75))))
        problems, _ = size_problems(tmp)
        assert len(problems) == 1 and "long_file.cpp" in problems[0], problems
    print("check_sizes.py: self-test ok")
    return 0


def main(argv):
    if len(argv) == 3 and argv[1] == "check":
        return report(*size_problems(argv[2]))
    if len(argv) == 2 and argv[1] == "self-test":
        return self_test()
    print(__doc__, file=sys.stderr)
    return 2


if __name__ == "__main__":
    sys.exit(main(sys.argv))
