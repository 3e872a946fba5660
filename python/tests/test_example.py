"""docs/python-example.py runs, plots, and shows both techniques converging."""
import subprocess
import sys

from conftest import SOURCE_DIR


def test_the_docs_example_runs(tmp_path):
    plot = tmp_path / "error.png"
    p = subprocess.run([sys.executable, SOURCE_DIR / "docs" / "python-example.py", "--size", "16",
                        "--max-spp", "16", "--reference-spp", "256", "-o", plot],
                       capture_output=True, text=True)
    assert p.returncode == 0, p.stderr
    assert plot.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    rows = [line.split() for line in p.stdout.splitlines()[1:] if line.split()[0] in
            ("bsdf", "mis")]
    errors = {}
    for technique, spp, error, _ in rows:
        errors.setdefault(technique, {})[int(spp)] = float(error)
    assert sorted(errors) == ["bsdf", "mis"]
    for by_spp in errors.values():
        assert sorted(by_spp) == [1, 2, 4, 8, 16]
        assert by_spp[16] < by_spp[1]  # 16x the samples: about a 16th of the error
