"""Tests of the section polars: polar files, NeuralFoil polars against thin-airfoil theory, interpolation.

Modules: perchpipe.aero.polars, polar_files, airfoils, neuralfoil, polar_names; perchpipe.stages.polars.

References: thin-airfoil theory (lift slope 2π per radian; Glauert's flap effectiveness
dcl/dδ = 2(π − θh + sin θh), cos θh = 1 − 2 x_h/c), and values written into the test files here.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
import yaml

from perchpipe.aero import airfoils as AF
from perchpipe.aero import neuralfoil as NF
from perchpipe.aero import polar_files as PF
from perchpipe.aero import polars as P
from perchpipe.stages import polars as SP
from perchpipe.tools.io import read_parquet

REPO = Path(__file__).resolve().parents[1]
SCHEMA = REPO / "workflow" / "schemas" / "config.schema.yaml"

# A realistic XFOIL 6.99 polar (NACA 2412, Re 1e6, a few angles).
XFOIL_TEXT = """\

       XFOIL         Version 6.99

 Calculated polar for: NACA 2412

 1 1 Reynolds number fixed          Mach number fixed

 xtrf =   1.000 (top)        1.000 (bottom)
 Mach =   0.000     Re =     1.000 e 6     Ncrit =   9.000

  alpha    CL        CD       CDp       CM     Top_Xtr  Bot_Xtr
 ------ -------- --------- --------- -------- -------- --------
  -4.000  -0.2133   0.00746   0.00231  -0.0530   0.7804   0.0911
  -2.000   0.0081   0.00623   0.00130  -0.0540   0.6905   0.3072
   0.000   0.2387   0.00583   0.00102  -0.0545   0.5934   0.7219
   2.000   0.4675   0.00617   0.00124  -0.0546   0.4970   0.9541
   4.000   0.6945   0.00697   0.00180  -0.0542   0.3837   1.0000
   6.000   0.9159   0.00826   0.00279  -0.0533   0.2473   1.0000
"""
XFOIL_ALPHA = [-4.0, -2.0, 0.0, 2.0, 4.0, 6.0]
XFOIL_CL = [-0.2133, 0.0081, 0.2387, 0.4675, 0.6945, 0.9159]
XFOIL_CD = [0.00746, 0.00623, 0.00583, 0.00617, 0.00697, 0.00826]
XFOIL_CM = [-0.0530, -0.0540, -0.0545, -0.0546, -0.0542, -0.0533]
# line numbers (1-based) in XFOIL_TEXT
XFOIL_HEADER_LINE = 11
XFOIL_FIRST_DATA_LINE = 13


def _thin_airfoil_grid() -> pd.DataFrame:
    """A thin-airfoil-like polar on a full 2 flap x 2 Re x 4 alpha grid (cl = 2π α + τ δ ...)."""
    rows = []
    for flap in (0.0, 10.0):
        for re_ in (1.0e5, 4.0e5):
            for alpha in (-4.0, 0.0, 4.0, 8.0):
                cl = 2 * math.pi * math.radians(alpha) + 3.83 * math.radians(flap) + (0.01 if re_ > 2e5 else 0.0)
                rows.append(
                    {
                        "alpha_deg": alpha,
                        "flap_deg": flap,
                        "Re": re_,
                        "cl": round(cl, 6),
                        "cd": round(0.01 + 0.01 * cl * cl, 6),
                        "cm": round(-0.01 * flap / 10.0, 6),
                    }
                )
    return pd.DataFrame(rows)


def _write(path: Path, text: str) -> Path:
    path.write_text(text)
    return path


def _csv_text(df: pd.DataFrame) -> str:
    return df.to_csv(index=False)


# ---------------------------------------------------------------------------- polar files


def test_xfoil_file_round_trip(tmp_path: Path) -> None:
    path = _write(tmp_path / "naca2412_re1e6.pol", XFOIL_TEXT)
    table = PF.read_polar_file(path)
    assert table.shape == (1, 1, 6)
    assert table.name == "NACA 2412"
    np.testing.assert_array_equal(table.alpha_deg, XFOIL_ALPHA)
    np.testing.assert_array_equal(table.flap_deg, [0.0])
    np.testing.assert_array_equal(table.reynolds, [1.0e6])
    np.testing.assert_array_equal(table.cl[0, 0], XFOIL_CL)
    np.testing.assert_array_equal(table.cd[0, 0], XFOIL_CD)
    np.testing.assert_array_equal(table.cm[0, 0], XFOIL_CM)
    assert table.confidence is None
    assert "XFOIL" in table.source and "Ncrit 9" in table.source
    # size-1 flap and Re dimensions are constant; alpha interpolates
    cl, cd, cm = table.curves(15.0, [2.0e5, 3.0e6], [1.0])
    np.testing.assert_allclose(cl, [[(0.2387 + 0.4675) / 2] * 1] * 2)
    # the same values through the frame
    back = P.PolarTable.from_frame(table.to_frame(), "x")
    np.testing.assert_array_equal(back.cl, table.cl)


def test_csv_file_round_trip(tmp_path: Path) -> None:
    df = _thin_airfoil_grid()
    shuffled = df.sample(frac=1.0, random_state=3)  # blocks interleaved; alpha order kept per block
    shuffled = shuffled.sort_values("alpha_deg", kind="stable")
    path = _write(tmp_path / "thin.csv", "# a thin-airfoil-like polar\n" + _csv_text(shuffled))
    table = PF.read_polar_file(path)
    assert table.shape == (2, 2, 4)
    np.testing.assert_array_equal(table.flap_deg, [0.0, 10.0])
    np.testing.assert_array_equal(table.reynolds, [1.0e5, 4.0e5])
    expected = P.PolarTable.from_frame(df, "thin")
    for key in ("cl", "cd", "cm"):
        np.testing.assert_array_equal(getattr(table, key), getattr(expected, key))
    frame = table.to_frame()
    assert list(frame.columns) == list(P.COLUMNS)
    merged = frame.merge(df, on=["alpha_deg", "flap_deg", "Re"], suffixes=("", "_in"))
    assert len(merged) == len(df)
    for key in ("cl", "cd", "cm"):
        np.testing.assert_array_equal(merged[key], merged[f"{key}_in"])
    assert frame["confidence"].isna().all()


def test_csv_without_flap_and_re(tmp_path: Path) -> None:
    text = "alpha_deg,cl,cd,cm,cdp\n-2,-0.2,0.01,-0.05,0.004\n0,0.0,0.009,-0.05,0.003\n2,0.22,0.01,-0.05,0.004\n"
    path = _write(tmp_path / "plain.csv", text)
    table = PF.read_polar_file(path)
    assert table.shape == (1, 1, 3)
    assert np.isnan(table.reynolds[0])  # Reynolds-independent
    np.testing.assert_allclose(table.curves(5.0, [1e5, 1e6], [1.0])[0], [[0.11], [0.11]])
    assert PF.read_polar_file(path, reynolds=3.0e5).reynolds.tolist() == [3.0e5]
    # round trip through the frame keeps the NaN Re
    back = P.PolarTable.from_frame(table.to_frame(), "plain")
    assert np.isnan(back.reynolds[0]) and back.confidence is None


def test_shipped_sample_polar() -> None:
    """resources/polars/thin_plate_sample.csv (README example) is thin-airfoil theory, exactly."""
    table = PF.read_polar_file(REPO / "resources" / "polars" / "thin_plate_sample.csv")
    assert table.shape == (3, 1, 11)
    slope, alpha0 = table.linear_fit((-2.0, 6.0), 0.0)
    assert slope == pytest.approx(2 * math.pi, rel=1e-5)
    assert alpha0 == pytest.approx(math.degrees(-0.04), abs=1e-4)
    dcl = (table.curves(10.0, [2e5], [0.0])[0] - table.curves(-10.0, [2e5], [0.0])[0])[0, 0]
    assert dcl / math.radians(20.0) == pytest.approx(P.flap_effectiveness_thin_airfoil(0.75), rel=1e-5)


def _xfoil_with(old: str, new: str) -> str:
    assert old in XFOIL_TEXT
    return XFOIL_TEXT.replace(old, new, 1)


GOOD_CSV = (
    "alpha_deg,flap_deg,Re,cl,cd,cm\n0,0,1e5,0.0,0.01,0\n2,0,1e5,0.2,0.01,0\n0,0,2e5,0.0,0.01,0\n2,0,2e5,0.21,0.01,0\n"
)


@pytest.mark.parametrize(
    ("name", "text", "line", "words"),
    [
        # XFOIL
        ("missing_cm.pol", _xfoil_with("CM     Top_Xtr", "Cq     Top_Xtr"), XFOIL_HEADER_LINE, ["missing column CM"]),
        ("no_re.pol", _xfoil_with("Re =     1.000 e 6", "Rn =     1.000 e 6"), XFOIL_HEADER_LINE, ["Re ="]),
        ("stars.pol", _xfoil_with("0.4675", "******"), XFOIL_FIRST_DATA_LINE + 3, ["non-numeric", "'******'", "CL"]),
        ("nan.pol", _xfoil_with("0.4675", "   NaN"), XFOIL_FIRST_DATA_LINE + 3, ["NaN", "CL"]),
        (
            "order.pol",
            _xfoil_with("   2.000   0.4675", "  -1.000   0.4675"),
            XFOIL_FIRST_DATA_LINE + 3,
            ["does not increase"],
        ),
        (
            "short.pol",
            _xfoil_with(
                "   0.000   0.2387   0.00583   0.00102  -0.0545   0.5934   0.7219", "   0.000   0.2387   0.00583"
            ),
            XFOIL_FIRST_DATA_LINE + 2,
            ["expected 7 fields", "got 3"],
        ),
        (
            "nodash.pol",
            _xfoil_with(" ------ -------- ---------", " xxxxxx -------- ---------"),
            XFOIL_HEADER_LINE + 1,
            ["dashed"],
        ),
        ("empty.pol", "", 1, ["empty"]),
        ("blank.txt", "\n   \n", 1, ["empty"]),
        # CSV
        ("missing.csv", "alpha_deg,cl,cd\n0,0.1,0.01\n", 1, ["missing column", "cm"]),
        ("word.csv", GOOD_CSV.replace("2,0,2e5,0.21", "2,0,2e5,abc"), 5, ["non-numeric", "'abc'", "cl"]),
        ("nan.csv", GOOD_CSV.replace("0,0,2e5,0.0,0.01", "0,0,2e5,nan,0.01"), 4, ["NaN", "cl"]),
        ("order.csv", GOOD_CSV.replace("2,0,2e5,0.21", "-1,0,2e5,0.21"), 5, ["does not increase", "Re=200000"]),
        (
            "hole.csv",
            GOOD_CSV + "0,5,1e5,0.1,0.01,0\n2,5,1e5,0.3,0.01,0\n",
            1,
            ["incomplete grid", "flap_deg=5, Re=200000"],
        ),
        ("alpha.csv", GOOD_CSV.replace("2,0,2e5,0.21", "4,0,2e5,0.41"), 4, ["incomplete grid", "same angles"]),
        ("fields.csv", GOOD_CSV.replace("2,0,2e5,0.21,0.01,0", "2,0,2e5,0.21,0.01"), 5, ["fields"]),
        ("header.csv", "# only a comment\n", 1, ["empty"]),
        ("nodata.csv", "alpha_deg,cl,cd,cm\n", 1, ["no data rows"]),
        # neither
        ("polar.json", '{"alpha": [0, 1]}\n', 1, ["unknown polar format"]),
    ],
)
def test_malformed_polar_files(tmp_path: Path, name: str, text: str, line: int, words: list[str]) -> None:
    path = _write(tmp_path / name, text)
    with pytest.raises(PF.PolarFileError) as info:
        PF.read_polar_file(path)
    message = str(info.value)
    assert message.startswith(f"{path}:{line}: "), message
    assert info.value.line == line and info.value.path == str(path)
    for word in words:
        assert word in message, message
    assert isinstance(info.value, ValueError)


# ---------------------------------------------------------------------------- issue 16: truncation, BOM, encodings

# XFOIL 6.99's own layout (iopol.f): the dashed rules end where the right-aligned fields end,
# 1X,F7.3 | F9.4 | F10.5 | F10.5 | F9.4 | F9.4 | F9.4.
XFOIL_699 = (
    XFOIL_TEXT[: XFOIL_TEXT.index("  alpha")]
    + """\
   alpha    CL        CD       CDp       CM     Top_Xtr  Bot_Xtr
  ------ -------- --------- --------- -------- -------- --------
  -4.000  -0.2133   0.00746   0.00231  -0.0530   0.7804   0.0911
  -2.000   0.0081   0.00623   0.00130  -0.0540   0.6905   0.3072
   0.000   0.2387   0.00583   0.00102  -0.0545   0.5934   0.7219
   4.000   0.6945   0.00697   0.00180  -0.0541   0.3837   1.0000
"""
)
# the same polar with the table ending at CM (alpha CL CD CDp CM): CM is the last column
XFOIL_699_TO_CM = "\n".join(
    line.replace("     Top_Xtr  Bot_Xtr", "")[:46] if n >= 11 else line
    for n, line in enumerate(XFOIL_699.split("\n"), 1)
)


def _cut(text: str, value: str, keep: int) -> str:
    """``text`` cut after the first ``keep`` characters of the last occurrence of ``value`` (no final newline)."""
    return text[: text.rindex(value) + keep]


def test_xfoil_699_layout_variants_are_read(tmp_path: Path) -> None:
    """The real 6.99 layout, also with CRLF, a BOM, no final newline, or the table ending at CM."""
    for name, text in (
        ("plain", XFOIL_699),
        ("crlf", XFOIL_699.replace("\n", "\r\n")),
        ("bom", "\ufeff" + XFOIL_699),
        ("no_newline", XFOIL_699.rstrip("\n")),
        ("to_cm", XFOIL_699_TO_CM),
    ):
        path = tmp_path / f"{name}.pol"
        path.write_bytes(text.encode("utf-8"))
        table = PF.read_polar_file(path)
        np.testing.assert_array_equal(table.cm[0, 0], [-0.0530, -0.0540, -0.0545, -0.0541], err_msg=name)
        assert table.name == "NACA 2412" and table.reynolds.tolist() == [1.0e6]


@pytest.mark.parametrize(
    ("text", "words"),
    [
        # the case: cut inside CM, the table's last column; read as cm = -0.0 today
        (_cut(XFOIL_699_TO_CM, "-0.0541", 4), ["field CM ('-0.0')", "ends at character 43", "46", "truncated"]),
        (_cut(XFOIL_699_TO_CM, "-0.0541", 6), ["field CM ('-0.054')", "truncated"]),  # one digit lost
        # cut inside CM of the full table: the row has 5 of the header's 7 fields
        (
            _cut(XFOIL_699, "-0.0541", 4),
            ["expected 7 fields", "alpha CL CD CDp CM Top_Xtr Bot_Xtr", "got 5", "truncated"],
        ),
        (_cut(XFOIL_699, "-0.0541", 7), ["expected 7 fields", "got 5", "truncated"]),  # cut between two fields
        (_cut(XFOIL_699, "1.0000", 3), ["field Bot_Xtr ('1.0')", "truncated"]),
        # the repository's older fixture layout (rules one column left of the fields) is fixed-width too
        (XFOIL_TEXT.rstrip("\n")[:-2], ["field Bot_Xtr ('1.00')", "truncated"]),
    ],
)
def test_xfoil_row_cut_inside_a_field_is_rejected(tmp_path: Path, text: str, words: list[str]) -> None:
    path = _write(tmp_path / "cut.pol", text)
    with pytest.raises(PF.PolarFileError) as info:
        PF.read_polar_file(path)
    message = str(info.value)
    assert message.startswith(f"{path}:{text.count(chr(10)) + 1}: "), message  # the last line: the cut row
    for word in words:
        assert word in message, message


@pytest.mark.parametrize(
    ("old", "new", "words"),
    [
        ("   0.5934   0.7219", "", ["expected 7 fields", "got 5"]),
        ("   0.5934   0.7219", "   0.5934   0.7219   1.0000", ["expected 7 fields", "got 8"]),
        ("   0.2387   0.00583", "  0.2387    0.00583", ["field CL ('0.2387')", "fixed-width", "alignment"]),
    ],
)
def test_xfoil_every_row_has_the_header_fields_and_layout(tmp_path: Path, old: str, new: str, words: list[str]) -> None:
    path = _write(tmp_path / "rows.pol", XFOIL_699.replace(old, new, 1))
    with pytest.raises(PF.PolarFileError, match=rf"^{path}:15: ") as info:
        PF.read_polar_file(path)
    for word in words:
        assert word in str(info.value), info.value


def test_free_format_xfoil_table_cut_at_the_end(tmp_path: Path) -> None:
    """Tab-separated rows have no column positions: a cut last field shows in its precision."""
    lines = XFOIL_699.split("\n")
    tabbed = "\n".join("\t".join(line.split()) if n > 12 and line else line for n, line in enumerate(lines, 1))
    assert PF.read_polar_file(_write(tmp_path / "tabs.pol", tabbed)).cm[0, 0, -1] == -0.0541
    path = _write(tmp_path / "tabs_cut.pol", tabbed.rstrip("\n")[:-3])
    with pytest.raises(
        PF.PolarFileError,
        match=rf"^{path}:16: truncated file: .* '1.0' has 1 decimals where the rows "
        "above have 4",
    ):
        PF.read_polar_file(path)


def test_csv_with_a_byte_order_mark(tmp_path: Path) -> None:
    """Excel's "CSV UTF-8" starts with a BOM: read like the same file without it (was: missing alpha_deg)."""
    path = tmp_path / "bom.csv"
    path.write_bytes(("\ufeff" + GOOD_CSV).encode("utf-8"))
    table = PF.read_polar_file(path)
    assert table.shape == (1, 2, 2)
    np.testing.assert_array_equal(table.cl, PF.read_polar_file(_write(tmp_path / "plain.csv", GOOD_CSV)).cl)
    crlf = tmp_path / "crlf.csv"
    crlf.write_bytes(("\ufeff" + GOOD_CSV).replace("\n", "\r\n").encode("utf-8"))
    np.testing.assert_array_equal(PF.read_polar_file(crlf).cl, table.cl)


FIXED_CSV = "alpha_deg,cl,cd,cm\n-2,-0.2000,0.0100,-0.0500\n0,0.0000,0.0090,-0.0510\n2,0.2200,0.0100,-0.0541\n"


@pytest.mark.parametrize(
    ("text", "line", "words"),
    [
        (
            FIXED_CSV.rstrip("\n")[:-2],
            4,
            ["truncated file", "'-0.05' has 2 decimals where the rows above have 4", "end the file with a newline"],
        ),
        (FIXED_CSV.rstrip("\n")[:-7], 4, ["truncated file", "(column cm) is empty"]),
        (FIXED_CSV.rstrip("\n")[:-8], 4, ["expected 4 fields", "got 3", "truncated"]),
        (FIXED_CSV.replace("\n", ",\n").replace("cm,", "cm", 1), 2, ["expected 4 fields", "got 5", "trailing comma"]),
        (FIXED_CSV.replace(",", "\t"), 1, ["missing column", "tab-separated"]),
        (FIXED_CSV.replace("0.0090", "inf"), 3, ["non-finite value 'inf' in column cd"]),
        (FIXED_CSV.replace("-0.0510", "NaN"), 3, ["NaN in column cm"]),
    ],
)
def test_csv_rows_cut_or_malformed(tmp_path: Path, text: str, line: int, words: list[str]) -> None:
    path = _write(tmp_path / "polar.csv", text)
    with pytest.raises(PF.PolarFileError, match=rf"^{path}:{line}: ") as info:
        PF.read_polar_file(path)
    for word in words:
        assert word in str(info.value), info.value


def test_csv_complete_without_final_newline(tmp_path: Path) -> None:
    """No final newline alone is fine: the last value keeps its column's precision, or ends with a newline."""
    assert PF.read_polar_file(_write(tmp_path / "a.csv", FIXED_CSV.rstrip("\n"))).cm[0, 0, -1] == -0.0541
    assert PF.read_polar_file(_write(tmp_path / "b.csv", FIXED_CSV[:-3] + "\n")).cm[0, 0, -1] == -0.05
    # trailing commas on every line: an unnamed empty column, ignored
    assert PF.read_polar_file(_write(tmp_path / "c.csv", FIXED_CSV.replace("\n", ",\n"))).shape == (1, 1, 3)


@pytest.mark.parametrize("suffix", [".csv", ".pol", ".dat"])
def test_non_utf8_bytes_name_their_line(tmp_path: Path, suffix: str) -> None:
    """A cp1252/Latin-1 byte is an error at its line, not a silent U+FFFD (was: errors="replace")."""
    text = {
        ".csv": "# alpha in \xb0\n" + FIXED_CSV,
        ".pol": XFOIL_699.replace("NACA 2412", "NACA 2412 modifi\xe9"),
        ".dat": "Profil modifi\xe9\n" + "\n".join(f"{x:g} {y:g}" for x, y in _HEXAGON) + "\n",
    }[suffix]
    path = tmp_path / f"latin1{suffix}"
    path.write_bytes(text.encode("latin-1"))
    line, column, byte = {".csv": (1, 12, "0xb0"), ".pol": (4, 40, "0xe9"), ".dat": (1, 14, "0xe9")}[suffix]
    error = AF.CoordinateFileError if suffix == ".dat" else PF.PolarFileError
    with pytest.raises(error, match=rf"^{path}:{line}: not UTF-8 text: byte {byte} at column {column}"):
        (AF.read_coordinates if suffix == ".dat" else PF.read_polar_file)(path)


_HEXAGON = [(1.0, 0.0), (0.5, 0.05), (0.0, 0.0), (0.5, -0.05), (1.0, -0.001), (0.75, -0.03)]


def test_dat_file_with_a_byte_order_mark(tmp_path: Path) -> None:
    path = tmp_path / "bom.dat"
    body = "MY FOIL\r\n" + "\r\n".join(f"{x:g} {y:g}" for x, y in _HEXAGON) + "\r\n"
    path.write_bytes(("\ufeff" + body).encode("utf-8"))
    name, coords = AF.read_coordinates(path)
    assert name == "MY FOIL"  # was "\ufeffMY FOIL"
    np.testing.assert_array_equal(coords, _HEXAGON)


# ---------------------------------------------------------------------------- coordinates


def _selig_lines(coords: np.ndarray) -> list[str]:
    return [f"{x:.6f} {y:.6f}" for x, y in coords]


def test_dat_files_selig_and_lednicer(tmp_path: Path) -> None:
    import aerosandbox as asb

    coords = asb.Airfoil("naca2412").coordinates  # Selig order, TE -> upper -> LE -> lower -> TE
    coords = np.round(coords, 6)
    le = int(np.argmin(coords[:, 0]))
    upper = coords[: le + 1][::-1]  # LE -> TE
    lower = coords[le:]  # LE -> TE
    selig = _write(tmp_path / "foil_selig.dat", "NACA 2412 (Selig)\n" + "\n".join(_selig_lines(coords)) + "\n")
    lednicer = _write(
        tmp_path / "foil_lednicer.dat",
        "NACA 2412 (Lednicer)\n"
        f"  {len(upper)}.  {len(lower)}.\n\n"
        + "\n".join(_selig_lines(upper))
        + "\n\n"
        + "\n".join(_selig_lines(lower))
        + "\n",
    )
    name_s, xy_s = AF.read_coordinates(selig)
    name_l, xy_l = AF.read_coordinates(lednicer)
    assert name_s == "NACA 2412 (Selig)" and name_l == "NACA 2412 (Lednicer)"
    np.testing.assert_allclose(xy_s, coords)
    np.testing.assert_allclose(xy_l, coords)
    # a NeuralFoil polar from the file equals the one by name
    grid = {"alpha_deg": [0.0, 4.0], "flap_deg": [0.0], "reynolds": [1.0e6]}
    by_file = NF.neuralfoil_polar(str(lednicer), **grid)
    by_name = NF.neuralfoil_polar("naca2412", **grid)
    np.testing.assert_allclose(by_file.cl, by_name.cl, atol=2e-3)
    assert "foil_lednicer.dat" in by_file.source


def test_malformed_dat_file(tmp_path: Path) -> None:
    path = _write(tmp_path / "bad.dat", "MY FOIL\n1.0 0.0\n0.5 0.05\n0.0 oops\n0.5 -0.05\n1.0 0.0\n")
    with pytest.raises(AF.CoordinateFileError, match=rf"^{path}:4: expected two numbers"):
        AF.read_coordinates(path)
    led = _write(tmp_path / "led.dat", "MY FOIL\n4. 4.\n0 0\n0.5 0.05\n1 0\n\n0 0\n0.5 -0.05\n1 0\n")
    with pytest.raises(AF.CoordinateFileError, match=r"led.dat:9: Lednicer header \(line 2\) announces 4 \+ 4"):
        AF.read_coordinates(led)
    with pytest.raises(ValueError, match="not in the UIUC airfoil database"):
        AF.load_airfoil("no_such_airfoil_xyz")


# ---------------------------------------------------------------------------- NeuralFoil physics


@pytest.fixture(scope="module")
def naca2412() -> P.PolarTable:
    return NF.neuralfoil_polar(
        "naca2412",
        alpha_deg=P.alpha_grid({"start": -20.0, "stop": 25.0, "step": 0.5}),
        flap_deg=[-10.0, -5.0, 0.0, 5.0, 10.0],
        reynolds=[1.0e6],
    )


@pytest.fixture(scope="module")
def e387() -> P.PolarTable:
    return NF.neuralfoil_polar(
        "e387",
        alpha_deg=P.alpha_grid({"start": -20.0, "stop": 25.0, "step": 0.5}),
        flap_deg=[0.0],
        reynolds=[1.0e5, 2.0e5, 4.0e5],
    )


@pytest.mark.parametrize(("which", "reynolds"), [("naca2412", 1.0e6), ("e387", 2.0e5)])
def test_lift_slope_and_stall(request: pytest.FixtureRequest, which: str, reynolds: float) -> None:
    table: P.PolarTable = request.getfixturevalue(which)
    slope, alpha0 = table.linear_fit((-2.0, 6.0), 0.0, reynolds)
    assert abs(slope / (2 * math.pi) - 1.0) < 0.10, slope
    assert -6.0 < alpha0 < 0.0  # cambered sections: negative zero-lift angle
    cl_max, alpha_stall = table.cl_max(0.0, reynolds)
    assert 8.0 < alpha_stall < 20.0 and 1.0 < cl_max < 2.0, (cl_max, alpha_stall)
    # the peak is a stall: cl falls clearly past it, and the attached range is below it
    after = table.curves(0.0, [reynolds], [alpha_stall + 4.0])[0][0, 0]
    assert after < cl_max - 0.05, (after, cl_max)
    assert np.all(table.curves(0.0, [reynolds], np.arange(-4.0, alpha_stall, 0.5))[0] < cl_max)
    # NeuralFoil is confident in the attached range
    assert table.confidence is not None
    r = int(np.argmin(np.abs(np.log(table.reynolds / reynolds))))
    attached = (table.alpha_deg >= -2.0) & (table.alpha_deg <= 6.0)
    assert np.all(table.confidence[table.flap_deg.tolist().index(0.0), r, attached] > 0.5)


def test_positive_flap_raises_cl_like_thin_airfoil_theory(naca2412: P.PolarTable) -> None:
    alphas = np.arange(-2.0, 4.01, 1.0)
    cl = {d: naca2412.curves(d, [1.0e6], alphas)[0][0] for d in (-10.0, -5.0, 0.0, 5.0, 10.0)}
    assert np.all(cl[10.0] > cl[5.0]) and np.all(cl[5.0] > cl[0.0]) and np.all(cl[0.0] > cl[-5.0])
    measured = np.mean(cl[5.0] - cl[-5.0]) / math.radians(10.0)
    theory = P.flap_effectiveness_thin_airfoil(0.75)
    tau = 1.0 - (math.acos(1 - 2 * 0.75) - math.sin(math.acos(1 - 2 * 0.75))) / math.pi
    assert theory == pytest.approx(2 * math.pi * tau) and theory == pytest.approx(3.8264, abs=1e-4)
    assert 0.5 < measured / theory < 1.2, (measured, theory)
    # positive flap: nose-down pitching moment
    assert np.all(naca2412.curves(5.0, [1.0e6], alphas)[2] < naca2412.curves(0.0, [1.0e6], alphas)[2])


# ---------------------------------------------------------------------------- interpolation


def test_curves_interpolates_linearly(naca2412: P.PolarTable, e387: P.PolarTable) -> None:
    t = e387
    cl, cd, cm = t.curves(0.0, t.reynolds, t.alpha_deg)
    assert cl.shape == (3, t.alpha_deg.size)
    np.testing.assert_allclose(cl, t.cl[0], rtol=0, atol=1e-14)
    np.testing.assert_allclose(cd, t.cd[0], rtol=0, atol=1e-14)
    np.testing.assert_allclose(cm, t.cm[0], rtol=0, atol=1e-14)
    # midway in alpha (and a quarter way)
    a = t.alpha_deg
    for frac in (0.5, 0.25):
        mid = a[:-1] + frac * np.diff(a)
        got = t.curves(0.0, [2.0e5], mid)[0][0]
        want = (1 - frac) * t.cl[0, 1, :-1] + frac * t.cl[0, 1, 1:]
        np.testing.assert_allclose(got, want, atol=1e-13)
    # geometric mean of two Re: midway in log(Re)
    got = t.curves(0.0, [math.sqrt(1.0e5 * 2.0e5)], a)[0][0]
    np.testing.assert_allclose(got, 0.5 * (t.cl[0, 0] + t.cl[0, 1]), atol=1e-13)
    # midway in flap, at once with alpha
    n = naca2412
    got = n.curves(2.5, [1.0e6], [0.25])[0][0, 0]
    i = int(np.searchsorted(n.alpha_deg, 0.0))
    corner = lambda f: 0.5 * n.cl[f, 0, i] + 0.5 * n.cl[f, 0, i + 1]  # noqa: E731
    assert got == pytest.approx(0.5 * corner(2) + 0.5 * corner(3), abs=1e-13)
    # clamping: flap, Re and alpha beyond the table take the end values
    np.testing.assert_allclose(n.curves(30.0, [1.0e6], a)[0], n.curves(10.0, [1.0e6], a)[0])
    np.testing.assert_allclose(
        t.curves(0.0, [1.0e4, 1.0e7], [-40.0, 40.0])[0],
        [[t.cl[0, 0, 0], t.cl[0, 0, -1]], [t.cl[0, -1, 0], t.cl[0, -1, -1]]],
    )
    # pointwise evaluation agrees with curves
    re_pts = np.array([1.2e5, 3.0e5, 2.0e5])
    a_pts = np.array([1.3, -7.7, 12.1])
    pts = t.evaluate(0.0, re_pts, a_pts)[0]
    full = t.curves(0.0, re_pts, a_pts)[0]
    np.testing.assert_allclose(pts, np.diag(full), atol=1e-14)


def test_linear_fit_recovers_a_line() -> None:
    alpha = np.arange(-6.0, 10.01, 2.0)
    slope_true, a0_true = 5.9, -2.5
    cl = slope_true * np.radians(alpha - a0_true)
    table = P.PolarTable(
        name="line",
        alpha_deg=alpha,
        flap_deg=[0.0],
        reynolds=[1e5, 1e6],
        cl=np.broadcast_to(cl, (1, 2, alpha.size)),
        cd=np.full((1, 2, alpha.size), 0.01),
        cm=np.zeros((1, 2, alpha.size)),
        source="test",
    )
    slope, a0 = table.linear_fit()
    assert slope == pytest.approx(slope_true) and a0 == pytest.approx(a0_true)
    slopes, a0s = table.linear_fit(reynolds=[1e5, 1e6])
    np.testing.assert_allclose(slopes, slope_true)
    with pytest.raises(ValueError, match="leaves the table"):
        table.linear_fit((-10.0, 6.0))


def test_table_validation() -> None:
    ok = dict(
        name="x",
        alpha_deg=[0.0, 1.0],
        flap_deg=[0.0],
        reynolds=[1e5],
        cl=np.zeros((1, 1, 2)),
        cd=np.zeros((1, 1, 2)),
        cm=np.zeros((1, 1, 2)),
        source="t",
    )
    P.PolarTable(**ok)
    with pytest.raises(ValueError, match="strictly increasing"):
        P.PolarTable(**{**ok, "alpha_deg": [1.0, 0.0]})
    with pytest.raises(ValueError, match="shape"):
        P.PolarTable(**{**ok, "cl": np.zeros((1, 2, 2))})
    with pytest.raises(ValueError, match="non-finite"):
        P.PolarTable(**{**ok, "cd": np.full((1, 1, 2), np.nan)})
    table = P.PolarTable(**ok)
    with pytest.raises(ValueError):
        table.cl[0, 0, 0] = 1.0  # read-only
    with pytest.raises(ValueError, match="full grid"):
        P.PolarTable.from_frame(_thin_airfoil_grid().iloc[1:], "holey")
    with pytest.raises(ValueError, match="whole multiple"):
        P.alpha_grid({"start": 0.0, "stop": 1.0, "step": 0.3})
    np.testing.assert_allclose(P.alpha_grid({"start": -20.0, "stop": 25.0, "step": 0.5})[[0, -1]], [-20.0, 25.0])


# ---------------------------------------------------------------------------- rule entry point


def test_run_writes_artifact(tmp_path: Path) -> None:
    grid = {
        "alpha_deg": {"start": -4.0, "stop": 8.0, "step": 2.0},
        "flap_deg": [-5.0, 0.0, 5.0],
        "reynolds": [1.0e5, 2.0e5],
        "model_size": "large",
        "n_crit": 9.0,
    }
    cfg = {"airfoil": {"source": "neuralfoil", "name": "sd7037", "hinge_x_over_c": 0.75}, "polar_grid": grid}
    out, log = tmp_path / "polars" / "wing_tip.parquet", tmp_path / "wing_tip.log"
    SP.run(airfoil="wing_tip", cfg=cfg, output=str(out), log=str(log))
    df, meta = read_parquet(out)
    assert list(df.columns) == list(P.COLUMNS) and len(df) == 3 * 2 * 7
    assert df["confidence"].between(0, 1).all()
    assert meta["artifact"] == "polars/airfoil"
    assert meta["config"]["airfoil"]["name"] == "sd7037"
    assert meta["extra"]["source"] == "neuralfoil" and meta["extra"]["model_size"] == "large"
    assert meta["extra"]["neuralfoil_version"] and meta["extra"]["airfoil"] == "wing_tip"
    text = log.read_text()
    assert "cl_max" in text and "lift_slope_per_rad" in text and "alpha_zero_lift_deg" in text
    back = P.PolarTable.from_frame(df, "wing_tip")
    assert back.shape == (3, 2, 7)

    # a file polar through the same entry point
    csv_path = _write(tmp_path / "thin.csv", _csv_text(_thin_airfoil_grid()))
    out2 = tmp_path / "polars" / "user.parquet"
    SP.run(airfoil="user", cfg={"airfoil": {"source": "file", "path": str(csv_path)}}, output=str(out2), log=None)
    df2, meta2 = read_parquet(out2)
    assert meta2["extra"]["source"] == "file" and len(meta2["extra"]["sha256"]) == 64
    np.testing.assert_array_equal(
        df2.sort_values(["flap_deg", "Re", "alpha_deg"])["cl"].to_numpy(),
        _thin_airfoil_grid().sort_values(["flap_deg", "Re", "alpha_deg"])["cl"].to_numpy(),
    )


# ---------------------------------------------------------------------------- config schema


def _validate(cfg: dict) -> dict:
    from snakemake.utils import validate

    validate(cfg, str(SCHEMA))
    return cfg


def test_schema_defaults_and_wrong_source() -> None:
    cfg = yaml.safe_load((REPO / "config" / "config.yaml").read_text())
    _validate(cfg)
    assert cfg["airfoils"]["tail"]["hinge_x_over_c"] == 0.25
    assert {"center_body", "wing_root", "wing_tip", "tail"} <= set(cfg["airfoils"])

    defaults = _validate({"seed": 1})  # every default filled in
    assert defaults["airfoils"]["wing_root"]["name"] == "sd7062"
    assert defaults["polar_grid"]["reynolds"] == [5.0e4, 1.0e5, 2.0e5, 4.0e5, 8.0e5]
    no_hinge = _validate({"airfoils": {"a": {"source": "neuralfoil", "name": "e387"}}})
    assert no_hinge["airfoils"]["a"]["hinge_x_over_c"] == 0.75

    from snakemake.exceptions import WorkflowError

    bad = yaml.safe_load((REPO / "config" / "config.yaml").read_text())
    bad["airfoils"]["tail"]["source"] = "xfoil"
    with pytest.raises(WorkflowError) as info:
        _validate(bad)
    text = str(info.value) + "".join(str(a) for a in info.value.args)
    assert "['airfoils']['tail']['source']" in text and "'xfoil' is not one of" in text, text
    with pytest.raises(WorkflowError, match="path"):
        _validate({"airfoils": {"user": {"source": "file"}}})


def test_a_parquet_file_given_as_a_polar_file_says_so(tmp_path) -> None:
    path = tmp_path / "wing_tip.parquet"
    pd.DataFrame({"alpha_deg": [0.0, 1.0]}).to_parquet(path)
    with pytest.raises(PF.PolarFileError, match=r"wing_tip.parquet:1: a Parquet file, not a polar file"):
        PF.read_polar_file(path)
