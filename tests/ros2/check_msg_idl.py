#!/usr/bin/python3
"""Checks that every msg/*.msg of a ROS 2 interface package defines the same type as the
msg/*.idl beside it: same fields in the same order (name, type, fixed array size, bound),
same constants (name, type, value), and no .msg without .idl or the reverse.

usage: check_msg_idl.py PACKAGE_DIR      (exit 0: all agree, 1: differences listed)
       check_msg_idl.py --self-test      (proves the checker catches each kind of difference)
"""
import os
import re
import sys

PRIMITIVES = {  # rosidl .msg type -> IDL type
    "bool": "boolean", "byte": "octet", "char": "uint8", "float32": "float", "float64": "double",
    "int8": "int8", "uint8": "uint8", "int16": "int16", "uint16": "uint16", "int32": "int32",
    "uint32": "uint32", "int64": "int64", "uint64": "uint64", "string": "string", "wstring": "wstring",
}


def msg_type_to_idl(t, pkg):
    """Element type of a .msg field, in IDL spelling."""
    m = re.fullmatch(r"(w?string)<=(\d+)", t)
    if m:
        return "%s<%s>" % (m.group(1), m.group(2))
    if t in PRIMITIVES:
        return PRIMITIVES[t]
    if "/" in t:
        p, n = t.split("/")
        return "%s::msg::%s" % (p, n)
    return "%s::msg::%s" % (pkg, t)


def parse_msg(text, pkg):
    """-> (fields [(name, elem_type, kind, size)], constants {name: (type, value)})."""
    fields, consts = [], {}
    for raw in text.splitlines():
        line = raw.split("#", 1)[0].strip()
        if not line:
            continue
        m = re.fullmatch(r"(\S+)\s+([A-Za-z_][A-Za-z0-9_]*)\s*=\s*(.+)", line)
        if m:
            consts[m.group(2)] = (msg_type_to_idl(m.group(1), pkg), m.group(3).strip())
            continue
        m = re.fullmatch(r"(\S+?)(\[(<=)?(\d*)\])?\s+([a-z][a-z0-9_]*)(\s+\S.*)?", line)
        if not m:
            raise ValueError("cannot parse .msg line: %r" % raw)
        if m.group(6):
            raise ValueError("default values are not supported here: %r" % raw)
        elem = msg_type_to_idl(m.group(1), pkg)
        if m.group(2) is None:
            kind, size = "single", None
        elif m.group(3):
            kind, size = "bounded", int(m.group(4))
        elif m.group(4):
            kind, size = "array", int(m.group(4))
        else:
            kind, size = "sequence", None
        fields.append((m.group(5), elem, kind, size))
    return fields, consts


def strip_idl_comments(text):
    text = re.sub(r"/\*.*?\*/", "", text, flags=re.S)
    text = re.sub(r"//[^\n]*", "", text)
    return "\n".join(l for l in text.splitlines() if not l.strip().startswith("#"))


def parse_idl(text, name):
    """-> (fields, constants) of struct `name` and module `name_Constants`."""
    text = strip_idl_comments(text)
    typedefs = {m.group(3): (m.group(1), int(m.group(4)))
                for m in re.finditer(r"typedef\s+([\w:<>]+)(\s+)(\w+)\s*\[(\d+)\]\s*;", text)}
    consts = {}
    cm = re.search(r"module\s+%s_Constants\s*\{(.*?)\}\s*;" % re.escape(name), text, flags=re.S)
    if cm:
        for m in re.finditer(r"const\s+([\w:<>]+)\s+(\w+)\s*=\s*([^;]+);", cm.group(1)):
            consts[m.group(2)] = (m.group(1), m.group(3).strip())
    sm = re.search(r"struct\s+%s\s*\{(.*?)\}\s*;" % re.escape(name), text, flags=re.S)
    if not sm:
        raise ValueError("no struct %s in the IDL" % name)
    pre = text[:sm.start()]
    if not re.search(r"@final\s*$", pre):
        raise ValueError("struct %s is not @final (Cyclone would insist on XCDR2)" % name)
    fields = []
    for decl in sm.group(1).split(";"):
        decl = " ".join(decl.split())
        if not decl:
            continue
        m = re.fullmatch(r"sequence\s*<\s*([\w:<>]+?)\s*(,\s*(\d+)\s*)?>\s+(\w+)", decl)
        if m:
            kind = "bounded" if m.group(3) else "sequence"
            fields.append((m.group(4), m.group(1), kind, int(m.group(3)) if m.group(3) else None))
            continue
        m = re.fullmatch(r"([\w:]+(?:\s*<\s*\d+\s*>)?)\s+(\w+)\s*(\[(\d+)\])?", decl)
        if not m:
            raise ValueError("cannot parse IDL member: %r" % decl)
        t = m.group(1).replace(" ", "")
        if m.group(3):
            fields.append((m.group(2), t, "array", int(m.group(4))))
        elif t in typedefs:
            fields.append((m.group(2), typedefs[t][0], "array", typedefs[t][1]))
        else:
            fields.append((m.group(2), t, "single", None))
    return fields, consts


def normalise_value(v):
    v = v.strip()
    if v.lower() in ("true", "false"):
        return v.lower()
    try:
        return repr(float(v)) if any(c in v for c in ".eE") else str(int(v, 0))
    except ValueError:
        return v.strip("'\"")


def compare(name, msg, idl):
    errors = []
    mf, mc = msg
    jf, jc = idl
    if len(mf) != len(jf):
        errors.append("%s: %d fields in .msg, %d in .idl" % (name, len(mf), len(jf)))
    for i, (a, b) in enumerate(zip(mf, jf)):
        if a != b:
            errors.append("%s: field %d differs: .msg %s vs .idl %s" % (name, i, a, b))
    for k in sorted(set(mc) | set(jc)):
        if k not in mc or k not in jc:
            errors.append("%s: constant %s only in %s" % (name, k, ".msg" if k in mc else ".idl"))
        elif mc[k][0] != jc[k][0] or normalise_value(mc[k][1]) != normalise_value(jc[k][1]):
            errors.append("%s: constant %s differs: .msg %s vs .idl %s" % (name, k, mc[k], jc[k]))
    return errors


def check_package(pkg_dir):
    pkg = os.path.basename(os.path.normpath(pkg_dir))
    msg_dir = os.path.join(pkg_dir, "msg")
    names = lambda ext: {f[:-len(ext)] for f in os.listdir(msg_dir) if f.endswith(ext)}
    msgs, idls = names(".msg"), names(".idl")
    errors = ["%s: .msg without .idl" % n for n in sorted(msgs - idls)]
    errors += ["%s: .idl without .msg" % n for n in sorted(idls - msgs)]
    checked = 0
    for n in sorted(msgs & idls):
        with open(os.path.join(msg_dir, n + ".msg")) as f:
            m = parse_msg(f.read(), pkg)
        with open(os.path.join(msg_dir, n + ".idl")) as f:
            j = parse_idl(f.read(), n)
        errors += compare(n, m, j)
        checked += 1
    return checked, errors


def self_test():
    idl = """module p { module msg { module T_Constants { const uint8 A = 1; };
             @final
             struct T { std_msgs::msg::Header header; double v[3]; sequence<p::msg::U> us; string<8> s; }; }; };"""
    good = "uint8 A=1\nstd_msgs/Header header\nfloat64[3] v\nU[] us\nstring<=8 s\n"
    assert compare("T", parse_msg(good, "p"), parse_idl(idl, "T")) == [], "identical types reported different"
    bad = {
        "renamed field": good.replace(" v\n", " w\n"),
        "other type": good.replace("float64[3]", "float32[3]"),
        "other array size": good.replace("[3]", "[4]"),
        "sequence vs array": good.replace("float64[3]", "float64[]"),
        "missing field": good.replace("string<=8 s\n", ""),
        "other bound": good.replace("<=8", "<=9"),
        "other constant value": good.replace("A=1", "A=2"),
        "extra constant": good + "uint8 B=3\n",
        "reordered": "uint8 A=1\nfloat64[3] v\nstd_msgs/Header header\nU[] us\nstring<=8 s\n",
    }
    for what, text in bad.items():
        assert compare("T", parse_msg(text, "p"), parse_idl(idl, "T")), "missed: " + what
    try:
        parse_idl(idl.replace("@final", ""), "T")
        raise AssertionError("missed: struct not @final")
    except ValueError:
        pass
    print("self-test: all %d kinds of difference detected" % (len(bad) + 1))


def main(argv):
    if len(argv) == 2 and argv[1] == "--self-test":
        self_test()
        return 0
    if len(argv) != 2:
        print(__doc__, file=sys.stderr)
        return 2
    checked, errors = check_package(argv[1])
    for e in errors:
        print("MISMATCH " + e)
    if errors:
        return 1
    if checked == 0:
        print("no .msg/.idl pairs found in %s/msg" % argv[1])
        return 1
    print("%d types: .msg and .idl agree field by field" % checked)
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
