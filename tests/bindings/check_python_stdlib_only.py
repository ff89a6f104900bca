# Test: the generated Python LCM types import only the standard library (no `lcm` module) and round-trip every type.
# Usage: check_python_stdlib_only.py TYPES_DIR   (the folder holding the generated vcalib/ package)
import ast
import importlib.abc
import os
import sys

types_dir = sys.argv[1]
package_dir = os.path.join(types_dir, "vcalib")
failures = []


def fail(msg):
    failures.append(msg)
    print("FAIL: " + msg)


def catches_import_error(handler):
    names = []
    if handler.type is None:
        return True
    for node in ast.walk(handler.type):
        if isinstance(node, ast.Name):
            names.append(node.id)
    return "ImportError" in names or "ModuleNotFoundError" in names


# 1. Statically: every import of every generated module. An import inside `try:` whose handler
#    catches ImportError is an optional fallback (lcm-gen's Python 2 `cStringIO`), not a dependency.
optional = set()
required = set()
modules = sorted(f for f in os.listdir(package_dir) if f.endswith(".py"))
if "__init__.py" not in modules or len(modules) < 2:
    fail("%s: expected __init__.py and one module per type, found %s" % (package_dir, modules))
for name in modules:
    tree = ast.parse(open(os.path.join(package_dir, name)).read(), name)
    fallback_nodes = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.Try) and any(catches_import_error(h) for h in node.handlers):
            for stmt in node.body:
                for sub in ast.walk(stmt):
                    fallback_nodes.add(id(sub))
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            tops = [a.name.split(".")[0] for a in node.names]
        elif isinstance(node, ast.ImportFrom):
            if node.level > 0:
                continue  # from .extrinsics_t import ...: the package itself
            tops = [node.module.split(".")[0]]
        else:
            continue
        (optional if id(node) in fallback_nodes else required).update((t, name) for t in tops)
for top, where in sorted(required):
    if top not in sys.stdlib_module_names:
        fail("%s imports %s, which is not in the standard library" % (where, top))
for top, where in sorted(optional | required):
    if top == "lcm":
        fail("%s imports the lcm module" % where)
print("generated modules: %s" % ", ".join(modules))
print("imports (required): %s" % ", ".join(sorted({t for t, _ in required})))
print("imports (optional fallbacks): %s" % (", ".join(sorted({t for t, _ in optional})) or "none"))


# 2. At run time, with `lcm` made unimportable (as on Debian 12, which packages no python3-lcm,
#    even where someone installed it): import the package, every module it loads is standard.
class NoLcm(importlib.abc.MetaPathFinder):
    def find_spec(self, fullname, path, target=None):
        if fullname == "lcm" or fullname.startswith("lcm."):
            raise ModuleNotFoundError("test: the lcm module is not available", name=fullname)
        return None


sys.meta_path.insert(0, NoLcm())
sys.path.insert(0, types_dir)
before = set(sys.modules)
import vcalib  # noqa: E402

if not os.path.samefile(os.path.dirname(vcalib.__file__), package_dir):
    fail("imported vcalib from %s, not %s" % (vcalib.__file__, package_dir))
for mod in sorted(set(sys.modules) - before):
    top = mod.split(".")[0]
    if top != "vcalib" and top not in sys.stdlib_module_names:
        fail("importing vcalib loaded %s, not a standard module" % mod)

# 3. Every type round-trips a message with values in every field (arrays sized by their
#    length fields), and a message of one type does not decode as another (fingerprints).
classes = [getattr(vcalib, n) for n in sorted(dir(vcalib)) if isinstance(getattr(vcalib, n), type)]
if sorted(c.__name__ for c in classes) != sorted(m[:-3] for m in modules if m != "__init__.py"):
    fail("package exports %s, modules are %s" % ([c.__name__ for c in classes], modules))


def sample(cls):
    m = cls()
    for i, field in enumerate(cls.__slots__):
        v = getattr(m, field)
        if field == "num_rejections":
            setattr(m, field, 2)
        elif field == "rejection_reason":
            setattr(m, field, ["speed_too_low", "yaw_rate_too_high"])
        elif field == "rejection_count":
            setattr(m, field, [7, 1 << 40])
        elif isinstance(v, bool):
            setattr(m, field, True)
        elif isinstance(v, int):
            setattr(m, field, (i % 3) + 1)
        elif isinstance(v, float):
            setattr(m, field, 0.25 * (i + 1))  # exact in float32 and float64
        elif isinstance(v, str):
            setattr(m, field, "%s-%d" % (field, i))
        elif isinstance(v, list):
            setattr(m, field, [0.5 * (i + k) for k in range(len(v))])
    return m


for cls in classes:
    m = sample(cls)
    data = m.encode()
    d = cls.decode(data)
    for field in cls.__slots__:
        a, b = getattr(m, field), getattr(d, field)
        if isinstance(b, tuple):
            b = list(b)  # decoded arrays are tuples
        same = a == b and type(a) is type(b)  # exact: every sample value is representable
        if not same:
            fail("%s.%s: encoded %r, decoded %r" % (cls.__name__, field, a, b))
    if d.encode() != data:
        fail("%s: decode + encode changed the bytes" % cls.__name__)
    for other in classes:
        if other is cls:
            continue
        try:
            other.decode(data)
            fail("%s bytes decoded as %s: the fingerprint check did not reject them" % (cls.__name__, other.__name__))
        except ValueError:
            pass
    print("%s: %d fields round-trip in %d bytes; fingerprint %s" % (
        cls.__name__, len(cls.__slots__), len(data), cls._get_packed_fingerprint().hex()))

if "lcm" in sys.modules:
    fail("the lcm module got imported")
print("FAILED: %d checks" % len(failures) if failures else "OK: the generated types need only the standard library")
sys.exit(1 if failures else 0)
