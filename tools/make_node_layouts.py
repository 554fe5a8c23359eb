"""Writes config/occupant_node.foxglove.json and config/occupant_node.plotjuggler.xml (the shipped layouts
of the occupant node's topics). Run from the repository root after changing the topic table."""

from __future__ import annotations

import json
from pathlib import Path
from xml.sax.saxutils import quoteattr

# (title, [(topic, field path below the message, label)]) of each time plot.
PLOTS = [
    ("Head and trunk vertical acceleration (m/s^2)", [
        ("/occupant/head/accel", "accel.linear.z", "head z"), ("/occupant/trunk/accel", "accel.linear.z", "trunk z")]),
    ("Head and trunk fore-aft acceleration (m/s^2)", [
        ("/occupant/head/accel", "accel.linear.x", "head x"), ("/occupant/trunk/accel", "accel.linear.x", "trunk x")]),
    ("Running r.m.s., vertical (m/s^2)", [
        ("/comfort/floor/running_rms", "vector.z", "floor z (Wk)"), ("/comfort/head/running_rms", "vector.z", "head z"),
        ("/comfort/trunk/running_rms", "vector.z", "trunk z")]),
    ("Floor exposure (m/s^2)", [
        ("/comfort/floor/exposure", "vector.x", "a_v"), ("/comfort/floor/exposure", "vector.y", "A(8) so far"),
        ("/comfort/floor/exposure", "vector.z", "A(8) projected")]),
    ("VDV (m/s^1.75)", [
        ("/comfort/floor/vdv", "vector.z", "floor z"), ("/comfort/head/vdv", "vector.z", "head z")]),
    ("Live STH peak", [
        ("/occupant/sth/peak", "vector.x", "frequency (Hz)"), ("/occupant/sth/peak", "vector.y", "gain"),
        ("/occupant/sth/peak", "vector.z", "mean coherence")]),
    ("Joint coordinates", [
        ("/occupant/joint_states", "position[1]", "hip vertical (m)"),
        ("/occupant/joint_states", "position[3]", "trunk angle (rad)"),
        ("/occupant/joint_states", "position[4]", "head angle (rad)")]),
]


def foxglove() -> dict:
    config: dict = {}
    ids = []
    for i, (title, series) in enumerate(PLOTS):
        panel = f"Plot!plot{i}"
        ids.append(panel)
        config[panel] = {"title": title, "paths": [
            {"value": f"{topic}.{path}", "enabled": True, "timestampMethod": "headerStamp", "label": label}
            for topic, path, label in series], "showLegend": True, "legendDisplay": "floating",
            "showXAxisLabels": True, "showYAxisLabels": True, "isSynced": True}
    config["3D!posture"] = {"followTf": "seat_floor", "scene": {},
                            "topics": {"/occupant/markers": {"visible": True}},
                            "cameraState": {"distance": 2.5, "perspective": True, "phi": 80, "thetaOffset": 90,
                                            "targetOffset": [0.0, 0.0, 0.5]}}
    config["Plot!sth"] = {"title": "STH curve: live H1 gain (row 1 of the array)", "paths": [
        {"value": "/occupant/sth/curve.data", "enabled": True, "timestampMethod": "receiveTime"}],
        "showLegend": True}
    config["DiagnosticSummary!diag"] = {"minLevel": 0, "pinnedIds": [], "hardwareIdFilter": "",
                                        "topicToRender": "/diagnostics"}
    config["RawMessages!exposure"] = {"topicPath": "/comfort/floor/exposure", "diffEnabled": False,
                                      "expansion": "all"}

    def column(panels: list[str]) -> dict | str:
        if len(panels) == 1:
            return panels[0]
        half = len(panels) // 2
        return {"first": column(panels[:half]), "second": column(panels[half:]), "direction": "column",
                "splitPercentage": 100.0 * half / len(panels)}

    layout = {"first": column(ids[:4]), "second": {
        "first": column(ids[4:]), "second": column(["3D!posture", "DiagnosticSummary!diag", "RawMessages!exposure"]),
        "direction": "row"}, "direction": "row", "splitPercentage": 40}
    return {"configById": config, "globalVariables": {}, "userNodes": {}, "playbackConfig": {"speed": 1.0},
            "layout": layout}


JOINTS = ("hip_fore_aft", "hip_vertical", "lower_body_angle", "trunk_angle", "head_angle")


def _plotjuggler_name(topic: str, path: str) -> str:
    """PlotJuggler's series name: fields joined by '/'; JointState is split by joint name."""
    if path.startswith("position["):
        return f"{topic}/{JOINTS[int(path[9:-1])]}/position"
    return topic + "/" + path.replace(".", "/")


def plotjuggler() -> str:
    colors = ["#1f77b4", "#d62728", "#2ca02c", "#ff7f0e"]
    areas = []
    for title, series in PLOTS:
        curves = "".join(f'       <curve name={quoteattr(_plotjuggler_name(topic, path))} color="{colors[i % 4]}"/>\n'
                         for i, (topic, path, _) in enumerate(series))
        areas.append(f'     <DockArea name={quoteattr(title)}>\n      <plot style="Lines" mode="TimeSeries" '
                     'flip_x="false" flip_y="false">\n       <range left="0" right="1" top="1" bottom="-1"/>\n'
                     f'       <limitY/>\n{curves}      </plot>\n     </DockArea>\n')
    sizes = ";".join([f"{1 / len(areas):.4f}"] * len(areas))
    topics = sorted({topic for _, series in PLOTS for topic, _, _ in series})
    selected = "".join(f'    <topic name="{t}"/>\n' for t in topics)
    return ("<?xml version='1.0' encoding='UTF-8'?>\n<root>\n"
            ' <tabbed_widget name="Main Window" parent="main_window">\n'
            '  <Tab containers="1" tab_name="occupant_node">\n   <Container>\n'
            f'    <DockSplitter orientation="-" sizes="{sizes}" count="{len(areas)}">\n' + "".join(areas)
            + '    </DockSplitter>\n   </Container>\n  </Tab>\n  <currentTabIndex index="0"/>\n </tabbed_widget>\n'
            ' <use_relative_time_offset enabled="1"/>\n <Plugins>\n  <plugin ID="ROS2 Topic Subscriber">\n'
            '   <use_header_stamp value="true"/>\n   <discard_large_arrays value="true"/>\n'
            '   <max_array_size value="500"/>\n   <selected_topics>\n' + selected
            + '   </selected_topics>\n  </plugin>\n  <plugin ID="DataLoad ROS2 bags">\n'
            '   <use_header_stamp value="true"/>\n   <discard_large_arrays value="true"/>\n'
            '   <max_array_size value="500"/>\n  </plugin>\n </Plugins>\n'
            " <customMathEquations/>\n <snippets/>\n</root>\n")


if __name__ == "__main__":
    Path("config/occupant_node.foxglove.json").write_text(json.dumps(foxglove(), indent=2) + "\n")
    Path("config/occupant_node.plotjuggler.xml").write_text(plotjuggler())
