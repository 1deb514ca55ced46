"""The C++ API's surface: what `cmake --install` gives a C++ user (the controller, its model and
parameters with their ranges, the status flags, validation and the value types) and nothing
more; the stages and pymath stay private (cpp/src/swmr). Read from CMakeLists.txt and the
headers; ctest's find_package_consumer checks the installed tree itself."""

import pathlib
import re

ROOT = pathlib.Path(__file__).resolve().parents[1]
PUBLIC_DIR = ROOT / "cpp" / "include" / "swmr"
PRIVATE_DIR = ROOT / "cpp" / "src" / "swmr"
PUBLIC = {"controller.hpp", "model.hpp", "param_ranges.hpp", "status.hpp", "types.hpp",
          "validate.hpp"}
PRIVATE = {"braking.hpp", "geometry.hpp", "guards.hpp", "icr.hpp", "kinematics.hpp",
           "limits.hpp", "projective.hpp", "pymath.hpp", "qp.hpp", "wedges.hpp"}
RESERVED = re.compile(r"\b_[A-Z]\w*|\b__\w+")
# Predefined macros a header may use (not declare).
PREDEFINED = {"__FILE__", "__LINE__", "__func__", "__cplusplus"}


def _cmake() -> str:
    return (ROOT / "CMakeLists.txt").read_text()


def _cmake_set(name: str) -> list[str]:
    m = re.search(rf"set\({name}\s+([^)]*)\)", _cmake())
    assert m, f"CMakeLists.txt sets no {name}"
    return m.group(1).split()


def _includes(path: pathlib.Path) -> list[str]:
    return re.findall(r'^\s*#\s*include\s+[<"]([^>"]+)[>"]', path.read_text(), flags=re.M)


def _code(text: str) -> str:
    """The text without comments and string or character literals."""
    text = re.sub(r"//[^\n]*|/\*.*?\*/", " ", text, flags=re.S)
    return re.sub(r'"(?:\\.|[^"\\\n])*"|\'(?:\\.|[^\'\\\n])*\'', '""', text)


def test_the_installed_headers_are_the_public_set():
    listed = _cmake_set("SWMR_PUBLIC_HEADERS")
    assert sorted(pathlib.PurePosixPath(h).name for h in listed) == sorted(PUBLIC)
    assert all(h.startswith("cpp/include/swmr/") for h in listed)
    assert {p.name for p in PUBLIC_DIR.iterdir()} == PUBLIC  # nothing else lives there
    installs = re.findall(r"install\((DIRECTORY|FILES)\s+([^\n)]*)", _cmake())
    headers = [args for kind, args in installs if "include" in args.lower() or "HEADERS" in args]
    assert headers == ["${SWMR_PUBLIC_HEADERS} DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/swmr"]


def test_the_private_headers_are_not_installed_and_stay_apart():
    assert {p.name for p in PRIVATE_DIR.glob("*.hpp")} == PRIVATE
    assert not PUBLIC & PRIVATE
    cmake = _cmake()
    # The private include directory reaches the core and swmr_internal only, never a user.
    assert re.search(r"PRIVATE \$\{CMAKE_CURRENT_SOURCE_DIR\}/cpp/src\)", cmake)
    assert "target_include_directories(swmr_internal INTERFACE ${CMAKE_CURRENT_SOURCE_DIR}/cpp/src)" in cmake
    assert "install(TARGETS swmr_internal" not in cmake


def test_no_public_header_includes_a_private_one():
    for name in sorted(PUBLIC):
        for inc in _includes(PUBLIC_DIR / name):
            if inc.startswith("swmr/"):
                assert inc[len("swmr/"):] in PUBLIC, f"{name} includes the private {inc}"
            else:
                assert "/" not in inc and "." not in inc, f"{name} includes {inc}"  # the standard library


def test_the_floating_point_flags_are_private():
    cmake = _cmake()
    assert "set(SWMR_FP_FLAGS -ffp-contract=off -fno-fast-math)" in cmake
    for m in re.finditer(r"target_compile_(options|definitions)\((\w+)\s+([^)]*)\)", cmake):
        target, args = m.group(2), m.group(3).split()
        if target == "swmr_core":
            assert "PUBLIC" not in args and "INTERFACE" not in args, m.group(0)
        if "${SWMR_FP_FLAGS}" in args or "${SWMR_PRIVATE_DEFINITIONS}" in args:
            assert target in {"swmr_core", "swmr_internal"}, m.group(0)
    # The bindings and the C++ tests, which compile the private headers, get them.
    assert "target_link_libraries(_core PRIVATE swmr_internal)" in cmake
    assert "target_link_libraries(_core_testing PRIVATE swmr_internal)" in cmake
    tests = (ROOT / "cpp" / "tests" / "CMakeLists.txt").read_text()
    assert "target_link_libraries(${name} PRIVATE swmr_internal)" in tests


def test_no_header_has_a_reserved_identifier():
    headers = sorted((ROOT / "cpp").rglob("*.hpp"))
    assert {PUBLIC_DIR / n for n in PUBLIC} | {PRIVATE_DIR / n for n in PRIVATE} <= set(headers)
    found = {str(p.relative_to(ROOT)): sorted(set(RESERVED.findall(_code(p.read_text())))
                                               - PREDEFINED) for p in headers}
    assert {p: ids for p, ids in found.items() if ids} == {}


def test_the_reserved_identifier_check_catches_one():
    text = "inline constexpr double _SLACK = 1e-12;  // _Comment\nint __x; const char* s = \"__n\";"
    assert RESERVED.findall(_code(text)) == ["_SLACK", "__x"]
