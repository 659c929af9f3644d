# The mocapz Python module (docs/PYTHON.md) against the CLI on the bundled sample: the same
# motions, the same joint positions (to 1e-4 cm, the CSV's precision), the same errors.
import glob
import os
import threading
import warnings

import numpy as np
import pytest

import mocapz
from conftest import FIXTURES, SAMPLE

AMC = os.path.join(SAMPLE, "cmu", "07", "07_05.amc")
BVH = os.path.join(SAMPLE, "cmu-bvh", "02", "02_01.bvh")


def csv_positions(path, joints):
    """frame,joint,x,y,z rows → (frames, joints, 3), joint names checked in order."""
    rows = np.genfromtxt(path, delimiter=",", skip_header=1, dtype=None, encoding="utf-8")
    names = [r[1] for r in rows[: len(joints)]]
    assert names == joints
    xyz = np.array([[r[2], r[3], r[4]] for r in rows], dtype=np.float64)
    return xyz.reshape(-1, len(joints), 3)


def test_compress_reports_progress_and_accounts_for_every_input(compressed):
    path, summary, calls = compressed
    assert os.path.getsize(path) == summary["archive_bytes"]
    assert summary["motions"] == 7 and summary["failed"] == []
    assert summary["ratio"] > 10
    assert summary["error"]["max_cm"] <= 1.0
    stages = [c[0] for c in calls]
    assert stages[0] == "parse" and "model" in stages and stages[-1] == "encode"
    for stage in ["parse", "encode"]:
        done = [c[1] for c in calls if c[0] == stage]
        total = {c[2] for c in calls if c[0] == stage}
        frames = [c[3] for c in calls if c[0] == stage]
        assert total == {7} and done == sorted(done) and done[-1] == 7
        assert frames == sorted(frames) and frames[-1] == 316 + 517 + 141 + 434 + 344 + 174 + 343
    assert all(c[4] == 2269 for c in calls if c[0] == "encode")


def test_compress_matches_the_cli_byte_for_byte_in_streams(compressed, cli, tmp_path):
    out = tmp_path / "cli.mcz.h5"
    cli("compress", SAMPLE, "-o", out, "--threads", 1)
    with mocapz.open(out) as a, mocapz.open(compressed[0]) as b:
        assert a.names == b.names
        for name in a.names:
            assert np.array_equal(a.channels(name)[0], b.channels(name)[0]), name


def test_compress_settings_config_and_bad_inputs(tmp_path):
    out = tmp_path / "loose.mcz.h5"
    bad = os.path.join(FIXTURES, "bvh", "bad", "channels_missing.bvh")
    with pytest.warns(UserWarning, match="1 input"):
        summary = mocapz.compress([os.path.join(SAMPLE, "cmu", "09"), bad], out, tolerance_cm=2.0)
    assert summary["motions"] == 1
    assert [p for p, _ in summary["failed"]] == [bad]
    assert "channels_missing.bvh:" in summary["failed"][0][1]
    with mocapz.open(out) as a:
        assert a.manifest["settings"]["tolerance_cm"] == 2.0
    with pytest.raises(mocapz.InputError, match="strict"):
        mocapz.compress([bad, os.path.join(SAMPLE, "cmu", "09")], tmp_path / "strict.mcz.h5", strict=True)
    assert not (tmp_path / "strict.mcz.h5").exists()
    with pytest.raises(mocapz.ConfigError, match="tolerance_cm"):
        mocapz.compress(SAMPLE, tmp_path / "x.mcz.h5", tolerance_cm="fine")
    with pytest.raises(mocapz.ConfigError, match="no_such_setting"):
        mocapz.compress(SAMPLE, tmp_path / "x.mcz.h5", no_such_setting=1)
    with pytest.raises(mocapz.OutputError, match="missing"):
        mocapz.compress(SAMPLE, tmp_path / "no" / "such" / "x.mcz.h5")


def test_progress_callback_exception_is_raised_and_nothing_written(tmp_path):
    def stop(stage, done, total, frames_done, frames_total):
        raise RuntimeError("stop here")

    with pytest.raises(RuntimeError, match="stop here"):
        mocapz.compress(os.path.join(SAMPLE, "cmu", "09"), tmp_path / "x.mcz.h5", progress=stop)
    assert not (tmp_path / "x.mcz.h5").exists()


def test_open_lists_motions(archive, cli):
    assert len(archive) == 7
    names = [m.name for m in archive]
    assert names == archive.names == sorted(names)
    info = archive["07_05"]  # the part after the last '/', as extract takes it
    assert info.name == "cmu/07/07_05" and info.frames == 517 and info.fps == 120.0
    assert info.format == "amc" and info.skeleton and info.source.endswith("07_05.amc")
    assert 0 < info.error["max_cm"] <= 1.0
    assert archive[info.index].name == archive[info].name == archive[-1 - (6 - info.index)].name
    assert "cmu/07/07_05" in archive and "07_99" not in archive
    assert archive["02_01"].format == "bvh"
    listed = cli("info", archive.path).stdout
    for name in names:
        assert name in listed
    with pytest.raises(KeyError, match="no motion named 'nope'"):
        archive.channels("nope")
    with pytest.raises(IndexError):
        archive[7]


@pytest.mark.parametrize("name", ["cmu/07/07_05", "cmu-bvh/02/02_01", "cmu/09/09_06"])
def test_positions_match_the_cli_csv(archive, cli, tmp_path, name):
    out = tmp_path / "x.csv"
    cli("extract", archive.path, "--motion", name, "-o", out)
    joints = archive.skeleton(name).joints
    expected = csv_positions(out, joints)
    got = archive.positions(name)
    assert got.dtype == np.float32 and got.shape == expected.shape == (archive[name].frames, len(joints), 3)
    assert np.abs(got - expected).max() < 1e-4


def test_channels_are_the_decoded_motion(archive, cli, tmp_path):
    name = "cmu-bvh/02/02_01"
    values, names = archive.channels(name)
    assert values.dtype == np.float32 and values.shape == (344, 132)
    assert names == archive.skeleton(name).channel_names and names[:3] == ["hip.Xposition", "hip.Yposition", "hip.Zposition"]
    out = tmp_path / "x.bvh"
    cli("extract", archive.path, "--motion", name, "-o", out)
    written, written_names = mocapz.read(out).channels()
    assert written_names == names
    assert np.abs(written - values).max() < 1e-3  # the BVH text's decimals


def test_decoded_positions_within_tolerance_of_the_originals(archive):
    for path in [AMC, BVH]:
        original = mocapz.read(path)
        decoded = archive.positions(original.name.split("/")[-1])
        error = np.linalg.norm(decoded.astype(np.float64) - original.positions(), axis=2).max()
        assert error <= 1.0 + 1e-4, path


def test_frame_slices_decode_the_same_numbers(archive):
    name = "cmu/07/07_05"
    full = archive.positions(name)
    values, _ = archive.channels(name)
    for frames in [slice(100, 200), slice(0, 1), slice(450, None), slice(-17, None), slice(3, 300, 7), range(10, 90, 4)]:
        key = frames if isinstance(frames, slice) else slice(frames.start, frames.stop, frames.step)
        assert np.array_equal(archive.positions(name, frames=frames), full[key]), frames
        assert np.array_equal(archive.channels(name, frames)[0], values[key]), frames
    assert archive.positions(name, frames=slice(600, 700)).shape == (0, full.shape[1], 3)
    window = archive.decode(name, frames=slice(100, 200))
    assert window.frames == 100 and np.array_equal(window.positions(), full[100:200])
    with pytest.raises(ValueError, match="step"):
        archive.positions(name, frames=slice(None, None, -1))
    with pytest.raises(TypeError, match="frames"):
        archive.positions(name, frames=[1, 2])


def test_skeleton(archive):
    for name in ["cmu/07/07_05", "cmu-bvh/02/02_01"]:
        s = archive.skeleton(name)
        rest, offsets, parents = s.rest_positions, s.offsets, s.parents
        assert len(s) == len(s.joints) == len(parents) == rest.shape[0] == offsets.shape[0]
        assert parents[0] == -1 and all(0 <= p < j for j, p in enumerate(parents) if j > 0)
        child = parents >= 0
        assert np.allclose(rest[child] - rest[parents[child]], offsets[child])
    assert archive.skeleton("cmu-bvh/02/02_01").format == "bvh" and archive.skeleton("07_05").format == "asf"


def test_read_amc_and_bvh(cli, tmp_path):
    for path, fmt in [(AMC, "amc"), (BVH, "bvh")]:
        m = mocapz.read(path)
        assert m.format == fmt and m.fps == 120.0
        out = tmp_path / (fmt + ".csv")
        cli("convert", path, "-o", out)
        expected = csv_positions(out, m.skeleton.joints)
        assert np.abs(m.positions() - expected).max() < 1e-4
        values, names = m.channels()
        assert values.shape == (m.frames, len(names)) == (len(m), len(m.skeleton.channel_names))
    assert mocapz.read(AMC, fps=60).fps == 60.0


def test_errors_carry_the_cli_messages(cli, tmp_path):
    bad = os.path.join(FIXTURES, "bvh", "bad", "channels_missing.bvh")
    with pytest.raises(mocapz.InputError) as e:
        mocapz.read(bad)
    message = cli("info", bad, check=False).stderr
    assert str(e.value) in message and "channels_missing.bvh:" in str(e.value)
    assert isinstance(e.value, ValueError) and isinstance(e.value, mocapz.Error)
    with pytest.raises(mocapz.InputError, match="no such file"):
        mocapz.read(tmp_path / "missing.amc")
    not_archive = tmp_path / "x.mcz.h5"
    not_archive.write_bytes(b"not an archive")
    with pytest.raises(mocapz.ArchiveError) as e:
        mocapz.open(not_archive)
    assert str(e.value).endswith("x.mcz.h5: not an HDF5 file (or unreadable)")
    assert str(e.value) in cli("extract", not_archive, "--motion", "a", "-o", tmp_path / "a.csv", check=False).stderr


def test_closed_archive(compressed):
    a = mocapz.open(compressed[0])
    a.close()
    with pytest.raises(ValueError, match="closed"):
        len(a)


def test_two_threads_decode_at_once(archive):
    names = archive.names
    expected = {n: archive.positions(n) for n in names}
    failures = []

    def work(order):
        try:
            for _ in range(3):
                for n in order:
                    if not np.array_equal(archive.positions(n), expected[n]):
                        failures.append(n)
        except Exception as e:  # reported below, not lost in the thread
            failures.append(repr(e))

    threads = [threading.Thread(target=work, args=(o,)) for o in (names, names[::-1])]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    assert failures == []


def test_every_frozen_format_reads():
    for path in sorted(glob.glob(os.path.join(FIXTURES, "archive", "format*_*.mcz.h5"))):
        with mocapz.open(path) as a:
            # The file name says the version it froze.
            assert a.format_version == int(os.path.basename(path)[len("format"):].split("_")[0])
            for m in a:
                assert a.positions(m.name).shape[0] == m.frames


def test_training_example_runs_and_learns(compressed):
    import re
    import subprocess
    import sys

    example = os.path.join(os.path.dirname(__file__), "..", "..", "docs", "examples", "train_windows.py")
    r = subprocess.run([sys.executable, example, str(compressed[0]), "--epochs", "2"], capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    assert "4 of 7 motions have 31 joints" in r.stdout
    errors = [float(e) for e in re.findall(r"error of the model before it ([0-9.]+) cm", r.stdout)]
    assert len(errors) == 2 and errors[1] < 0.8 * errors[0], r.stdout
    assert re.search(r"data alone .* = [0-9,]+ frames/s", r.stdout)


def test_extract_writes_files_like_the_originals(archive, cli, tmp_path):
    folder = tmp_path / "made" / "by" / "extract"  # -o DIR/ makes it
    cli("extract", archive.path, "--all", "-o", str(folder) + "/")
    for m in archive:
        ext = "." + m.format
        written, original = folder / (m.name + ext), os.path.join(SAMPLE, m.name + ext)
        ratio = os.path.getsize(written) / os.path.getsize(original)
        assert 0.8 < ratio < 1.1, (m.name, ratio)  # the source's 6 significant digits, not 17
        asf = None if m.format == "bvh" else str(written)[:-4] + ".asf"
        error = np.linalg.norm(mocapz.read(written, asf=asf).positions().astype(np.float64)
                               - mocapz.read(original).positions(), axis=2).max()
        assert error <= 1.0 + 1e-4, (m.name, error)  # float32 positions: 1e-4 of slack
    exact = tmp_path / "exact.bvh"
    cli("extract", archive.path, "--motion", "02_01", "-o", exact, "--precision", "exact")
    assert np.array_equal(mocapz.read(exact).channels()[0], archive.channels("02_01")[0])
    assert os.path.getsize(exact) > 1.3 * os.path.getsize(folder / "cmu-bvh" / "02" / "02_01.bvh")
    r = cli("extract", archive.path, "--motion", "02_01", "-o", tmp_path / "x.bvh", "--precision", "40", check=False)
    assert r.returncode == 2 and "--precision 40: expected source, exact or a digit count" in r.stderr


def test_cli_progress_lines_and_quiet(cli, tmp_path):
    r = cli("compress", SAMPLE, "-o", tmp_path / "a.mcz.h5")
    lines = [l for l in r.stderr.splitlines() if l.startswith("mocapz: ")]
    stages = [l.split()[1] for l in lines]
    assert stages[0] == "parse" and "model" in stages and stages[-1] == "encode", r.stderr
    assert "7/7 motions  2269/2269 frames" in lines[-1] and "frames/s" in lines[-1], lines[-1]
    assert not any(l.startswith("mocapz: ") for l in cli("compress", SAMPLE, "-o", tmp_path / "b.mcz.h5", "--quiet").stderr.splitlines())
    r = cli("verify", tmp_path / "a.mcz.h5", "--against", SAMPLE)
    assert "mocapz: compare 7/7 motions  2269/2269 frames" in r.stderr, r.stderr
    r = cli("extract", tmp_path / "a.mcz.h5", "--all", "-o", str(tmp_path / "x") + "/")
    assert "mocapz: extract 7/7 motions  2269/2269 frames" in r.stderr, r.stderr


def test_names_that_are_not_utf8(tmp_path):
    # A Latin-1 file name: its motion's name comes back as os.fsdecode gives it (lone
    # surrogates) and finds the motion again; messages show the byte as U+FFFD.
    folder = tmp_path / "latin1"
    folder.mkdir()
    name = os.fsdecode(b"caf\xe9")
    with open(os.path.join(os.fsencode(folder), b"caf\xe9.bvh"), "wb") as f:
        f.write(open(BVH, "rb").read())
    mocapz.compress(folder, tmp_path / "l.mcz.h5")
    with mocapz.open(tmp_path / "l.mcz.h5") as a:
        assert a.names == [name] and [m.name for m in a] == [name]
        assert a[name].source.endswith(name + ".bvh")
        assert a.positions(name).shape[0] == 344 and name in a
        assert a.positions(os.fsencode(name)).shape[0] == 344
        with pytest.raises(KeyError, match="no motion named 'caf\ufffd2'"):
            a.positions(os.fsdecode(b"caf\xe92"))
    assert mocapz.read(os.path.join(os.fsencode(folder), b"caf\xe9.bvh")).name == name
