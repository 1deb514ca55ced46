"""Every file reader is bounded: TOML size and nesting, a robot file's wheel count, a log's
declared array sizes and member sizes; a planted output manifest deletes nothing. Each refusal
is one line naming the file and the limit, fast, never a RecursionError or MemoryError."""

import json
import struct
import subprocess
import sys
import time
import zipfile

import numpy as np
import pytest

import swmr
from swmr.formats.bounds import LOG_BYTES_MAX, TOML_BYTES_MAX, WHEELS_MAX
from swmr.front.cli import main


def _one_line(args, capsys, *fragments):
    assert main(args) == 1
    err = capsys.readouterr().err
    assert "Traceback" not in err and len(err.strip().splitlines()) == 1, err
    for f in fragments:
        assert f in err, err


def test_a_deeply_nested_toml_is_one_line(tmp_path, capsys):
    deep = tmp_path / "deep.toml"
    deep.write_text("hip_positions = " + "[" * 100_000 + "]" * 100_000 + "\n")
    t0 = time.perf_counter()
    _one_line(["robot", "check", str(deep)], capsys, "nested deeper than 16 levels")
    assert time.perf_counter() - t0 < 2.0
    mid = tmp_path / "mid.toml"  # deeper than the limit, shallower than Python's recursion limit
    mid.write_text("a = " + "[" * 40 + "]" * 40 + "\n")
    with pytest.raises(swmr.ConfigError, match="nested deeper than 16"):
        swmr.formats.io.load_params(mid)


def test_a_huge_toml_is_refused_before_it_is_read(tmp_path, capsys):
    big = tmp_path / "big.toml"
    with big.open("wb") as fh:
        fh.truncate(TOML_BYTES_MAX + 1)  # sparse: no time to write it
    _one_line(["robot", "check", str(big)], capsys, f"a TOML robot file has at most {TOML_BYTES_MAX} bytes")


def test_a_robot_file_of_20000_wheels_is_refused_fast(tmp_path, capsys, mpo700):
    text = swmr.formats.io.robot_to_toml(mpo700)
    n = 20_000
    lines = [line for line in text.splitlines() if not line.startswith(("hip_positions", "steer_joint_names",
                                                                         "drive_joint_names"))]
    lines.append("hip_positions = [" + ", ".join(f"[{0.01 * i}, 0.5]" for i in range(n)) + "]")
    path = tmp_path / "many.toml"
    path.write_text("\n".join(lines) + "\n")
    assert path.stat().st_size > 300_000
    t0 = time.perf_counter()
    _one_line(["robot", "check", str(path)], capsys, f"{n} wheels", f"at most {WHEELS_MAX}")
    assert time.perf_counter() - t0 < 5.0


def test_a_robot_of_the_cap_loads_in_bounded_time(tmp_path, mpo700):
    import math

    n = WHEELS_MAX
    text = swmr.formats.io.robot_to_toml(mpo700)
    lines = [line for line in text.splitlines() if not line.startswith(("hip_positions", "steer_joint_names",
                                                                         "drive_joint_names"))]
    hips = [(2.0 * math.cos(2 * math.pi * i / n), 2.0 * math.sin(2 * math.pi * i / n)) for i in range(n)]
    lines.append("hip_positions = [" + ", ".join(f"[{x!r}, {y!r}]" for x, y in hips) + "]")
    path = tmp_path / "cap.toml"
    path.write_text("\n".join(lines) + "\n")
    t0 = time.perf_counter()
    model = swmr.load_robot(path)
    assert model.num_wheels == n and time.perf_counter() - t0 < 2.0


def _log(tmp_path, mpo700):
    path = tmp_path / "log.npz"
    swmr.simulate(mpo700, swmr.BenchmarkTrajectory(mpo700), duration=0.5).save(path)
    return path


def test_a_log_declaring_a_huge_array_is_refused_without_allocating(tmp_path, mpo700):
    good = _log(tmp_path, mpo700)
    assert swmr.SimLog.load(good).num_steps > 0
    bad = tmp_path / "bad.npz"
    with zipfile.ZipFile(good) as src, zipfile.ZipFile(bad, "w") as dst:
        for info in src.infolist():
            data = src.read(info)
            if info.filename == "t.npy":  # the same bytes, a header declaring 1e12 elements
                header = "{'descr': '<f8', 'fortran_order': False, 'shape': (1000000000000,), }"
                header = header.ljust(118) + "\n"
                data = b"\x93NUMPY\x01\x00" + struct.pack("<H", len(header)) + header.encode() + b"\x00" * 64
            dst.writestr(info.filename, data)
    with pytest.raises(swmr.ConfigError, match=r"member 't.npy' declares 8000000000000 bytes"):
        swmr.SimLog.load(bad)


def test_a_log_whose_members_declare_too_much_is_refused(tmp_path, mpo700):
    good = _log(tmp_path, mpo700)
    raw = bytearray(good.read_bytes())
    # The central directory's uncompressed size of the first member: 4 GB (a zip bomb's claim).
    at = raw.index(b"PK\x01\x02")
    raw[at + 24:at + 28] = struct.pack("<I", 0xF0000000)
    bomb = tmp_path / "bomb.npz"
    bomb.write_bytes(bytes(raw))
    with pytest.raises(swmr.ConfigError, match=f"a swmr log read here has at most {LOG_BYTES_MAX} bytes"):
        swmr.SimLog.load(bomb)


def test_an_object_array_in_a_log_is_refused(tmp_path):
    path = tmp_path / "obj.npz"
    np.savez(path, t=np.zeros(3), meta=np.array("{}"), x=np.array([{"a": 1}], dtype=object))
    with pytest.raises(swmr.ConfigError, match="Python objects"):
        swmr.SimLog.load(path)


def test_a_planted_manifest_deletes_nothing_and_an_edited_output_is_kept(tmp_path):
    out = tmp_path / "o"
    out.mkdir()
    (out / "notes.txt").write_text("mine\n")
    (out / ".swmr-outputs.json").write_text(json.dumps({"files": {"notes.txt": "0" * 64}}))
    assert main(["benchmark", "--no-plots", "--quiet", "--out", str(out)]) == 0
    assert (out / "notes.txt").read_text() == "mine\n"
    (out / ".swmr-outputs.json").write_text(json.dumps({"files": ["notes.txt"]}))  # the older form
    assert main(["benchmark", "--no-plots", "--quiet", "--out", str(out)]) == 0
    assert (out / "notes.txt").exists()
    manifest = json.loads((out / ".swmr-outputs.json").read_text())["files"]
    assert set(manifest) == set(swmr.front.cli.runs.RUN_FILES) and all(len(h) == 64 for h in manifest.values())
    # A file swmr wrote, then edited by its user: not swmr's any more.
    name = sorted(manifest)[0]
    (out / name).write_text("edited\n")
    manifest["extra.csv"] = manifest.pop(name)  # ... and a planted entry with a real file's hash
    (out / "extra.csv").write_text("other\n")
    (out / ".swmr-outputs.json").write_text(json.dumps({"files": {**manifest, name: "f" * 64}}))
    assert main(["compare", "--no-plots", "--quiet", "--stress-steps", "20", "--plants", "ideal", "--out", str(out)]) == 0
    assert (out / name).read_text() == "edited\n" and (out / "extra.csv").exists()
