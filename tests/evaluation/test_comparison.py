"""The report's per-policy table cells (exo_rl.evaluation.comparison)."""

from walking_records import make_record

from exo_rl.evaluation.comparison import comparison_table
from exo_rl.evaluation.document import Cell
from exo_rl.evaluation.metrics import episode_metrics


def test_cells_of_missing_values_and_tied_best_values():
    def metrics(*records):
        return [episode_metrics(r) for r in records]

    table = comparison_table(
        {
            "twin a": metrics(make_record(0, impaired_offset_deg=2.0)),
            "twin b": metrics(make_record(0, impaired_offset_deg=2.0)),
            "half stiff": metrics(
                make_record(0, torque=True), make_record(1, torque=True, stiff=True)
            ),
            "stiff": metrics(make_record(0, stiff=True), make_record(1, stiff=True)),
        }
    )
    header = table.header
    rows = {row[0].text: row for row in table.rows}
    hip = header.index("impaired hip RMSE (deg)")
    swing = header.index("impaired hip peak torque, swing (N·m)")
    assert rows["twin a"][hip] == rows["twin b"][hip] == Cell("2.00", bold=True)  # one episode
    assert not rows["stiff"][hip].bold and rows["stiff"][hip].text == "5.00 ± 0.00"
    assert rows["half stiff"][swing].text == "8.0 (n = 1)"  # one episode without swing
    assert rows["stiff"][swing].text == "–"
