"""SSP 1.0 system structure files: writing and (safely) reading SSD, SSV and ``.ssp`` archives.

Prefixes are the literal ``ssd:``, ``ssc:``, ``ssv:``, ``osp:`` with every namespace declared on the root
element: libcosim's parser matches literal prefixes (docs/theory.md §F3). Reading rejects XML with a
DOCTYPE (entity bombs, external entities; detected by the parser itself, in any encoding) and archive members
that would land outside the extraction folder (zip-slip) or are links.
"""

from __future__ import annotations

import shutil
import tempfile
import zipfile
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any
from xml.etree import ElementTree as ET

from cosim_master import Connection
from cosim_master.archive import UnsafeArchiveError, check_xml, safe_extract
from thermoflutter.io.units import fmi_base_unit

NS = {
    "ssd": "http://ssp-standard.org/SSP1/SystemStructureDescription",
    "ssc": "http://ssp-standard.org/SSP1/SystemStructureCommon",
    "ssv": "http://ssp-standard.org/SSP1/SystemStructureParameterValues",
    "osp": "http://opensimulationplatform.com/SSP/OSPAnnotations",
    "tf": "https://thermoflutter.invalid/SSP/Coupling",
}
COUPLING_ANNOTATION = "org.thermoflutter.coupling"


class SSPError(ValueError):
    """A malformed or unsafe SSP/SSD/SSV file."""


@dataclass
class Connector:
    name: str
    kind: str  # input | output | parameter
    unit: str | None = None


@dataclass
class ComponentSpec:
    name: str
    source: str  # e.g. resources/thermal.fmu
    connectors: list[Connector] = field(default_factory=list)
    parameter_sources: list[str] = field(default_factory=list)  # .ssv URIs


@dataclass
class SystemSpec:
    name: str
    components: dict[str, ComponentSpec]
    connections: list[Connection]
    start_time: float = 0.0
    stop_time: float = 1000.0
    step_size: float = 0.1
    coupling: dict[str, str] = field(default_factory=dict)


def _q(prefix: str, tag: str) -> str:
    return f"{prefix}:{tag}"


def _fmt(x: float) -> str:
    return repr(float(x))


def system_to_ssd(system: SystemSpec) -> str:
    """Serialize a system to SSD text (SSP 1.0, literal prefixes, namespaces on the root)."""
    attrs = {f"xmlns:{p}": uri for p, uri in NS.items()}
    attrs.update(name=system.name, version="1.0")
    root = ET.Element("ssd:SystemStructureDescription", attrs)
    sys_el = ET.SubElement(root, "ssd:System", name=system.name)
    elements = ET.SubElement(sys_el, "ssd:Elements")
    units: set[str] = set()
    for comp in system.components.values():
        c = ET.SubElement(
            elements,
            "ssd:Component",
            name=comp.name,
            type="application/x-fmu-sharedlibrary",
            source=comp.source,
            implementation="CoSimulation",
        )
        cons = ET.SubElement(c, "ssd:Connectors")
        for con in comp.connectors:
            ce = ET.SubElement(cons, "ssd:Connector", name=con.name, kind=con.kind)
            real_attrs = {}
            if con.unit and con.unit != "1":
                real_attrs["unit"] = con.unit
                units.add(con.unit)
            ET.SubElement(ce, "ssc:Real", real_attrs)
        if comp.parameter_sources:
            pbs = ET.SubElement(c, "ssd:ParameterBindings")
            for src in comp.parameter_sources:
                ET.SubElement(pbs, "ssd:ParameterBinding", source=src)
    conns = ET.SubElement(sys_el, "ssd:Connections")
    for cn in system.connections:
        ET.SubElement(
            conns,
            "ssd:Connection",
            startElement=cn.src,
            startConnector=cn.src_var,
            endElement=cn.dst,
            endConnector=cn.dst_var,
        )
    if units:
        u_el = ET.SubElement(root, "ssd:Units")
        for u in sorted(units):
            ue = ET.SubElement(u_el, "ssc:Unit", name=u)
            ET.SubElement(ue, "ssc:BaseUnit", fmi_base_unit(u))
    de = ET.SubElement(
        root, "ssd:DefaultExperiment", startTime=_fmt(system.start_time), stopTime=_fmt(system.stop_time)
    )
    ann = ET.SubElement(ET.SubElement(de, "ssd:Annotations"), "ssc:Annotation", type="com.opensimulationplatform")
    ET.SubElement(ET.SubElement(ann, "osp:Algorithm"), "osp:FixedStepAlgorithm", baseStepSize=_fmt(system.step_size))
    if system.coupling:
        anns = ET.SubElement(sys_el, "ssd:Annotations")
        a = ET.SubElement(anns, "ssc:Annotation", type=COUPLING_ANNOTATION)
        ET.SubElement(a, "tf:CouplingSettings", {k: str(v) for k, v in system.coupling.items()})
    ET.indent(root)
    return '<?xml version="1.0" encoding="UTF-8"?>\n' + ET.tostring(root, encoding="unicode") + "\n"


def params_to_ssv(name: str, params: dict[str, Any], units: dict[str, str] | None = None, description: str = "") -> str:
    """Serialize a parameter set (name -> float/int/bool) to SSV text; ``description`` (the SSP ``description``
    attribute of the set) says what the set is, e.g. a composite boom's stacking and its ply-angle convention."""
    units = units or {}
    attrs = {"xmlns:ssv": NS["ssv"], "xmlns:ssc": NS["ssc"], "version": "1.0", "name": name}
    if description:
        attrs["description"] = description
    root = ET.Element("ssv:ParameterSet", attrs)
    ps = ET.SubElement(root, "ssv:Parameters")
    used: set[str] = set()
    for pname, value in params.items():
        p = ET.SubElement(ps, "ssv:Parameter", name=pname)
        if isinstance(value, bool):
            ET.SubElement(p, "ssv:Boolean", value=str(value).lower())
        elif isinstance(value, int):
            ET.SubElement(p, "ssv:Integer", value=str(value))
        else:
            attrs = {"value": _fmt(value)}
            u = units.get(pname)
            if u and u != "1":
                attrs["unit"] = u
                used.add(u)
            ET.SubElement(p, "ssv:Real", attrs)
    if used:
        u_el = ET.SubElement(root, "ssv:Units")
        for u in sorted(used):
            ue = ET.SubElement(u_el, "ssc:Unit", name=u)
            ET.SubElement(ue, "ssc:BaseUnit", fmi_base_unit(u))
    ET.indent(root)
    return '<?xml version="1.0" encoding="UTF-8"?>\n' + ET.tostring(root, encoding="unicode") + "\n"


# ------------------------------------------------------------------------------------------- reading
def _safe_parse(data: bytes, what: str) -> ET.Element:
    """Parse untrusted XML: any DOCTYPE or entity declaration is refused before anything is expanded, in any
    encoding expat reads (:func:`cosim_master.archive.check_xml`), then the document is parsed."""
    try:
        check_xml(data, what)
    except ValueError as exc:  # UnsafeXMLError or malformed XML
        raise SSPError(str(exc)) from None
    try:
        return ET.fromstring(data)
    except ET.ParseError as exc:
        raise SSPError(f"{what}: not well-formed XML: {exc}") from exc


def _tag(el: ET.Element) -> str:
    return el.tag.split("}", 1)[-1]


def read_ssv(data: bytes, what: str = "SSV") -> dict[str, Any]:
    root = _safe_parse(data, what)
    if _tag(root) != "ParameterSet":
        raise SSPError(f"{what}: root element is {_tag(root)!r}, expected ssv:ParameterSet")
    params: dict[str, Any] = {}
    for p in root.iter(f"{{{NS['ssv']}}}Parameter"):
        name = p.get("name")
        if not name or len(p) == 0:
            raise SSPError(f"{what}: parameter without a name or value")
        v = p[0]
        kind, raw = _tag(v), v.get("value")
        if raw is None:
            raise SSPError(f"{what}: parameter {name!r} has no value")
        try:
            if kind == "Real":
                params[name] = float(raw)
            elif kind == "Integer":
                params[name] = int(raw)
            elif kind == "Boolean":
                params[name] = raw.strip().lower() in ("true", "1")
            else:
                params[name] = raw
        except ValueError:
            raise SSPError(f"{what}: parameter {name!r} has an unreadable {kind} value {raw!r}") from None
    return params


def read_ssd(data: bytes, what: str = "SystemStructure.ssd") -> SystemSpec:
    root = _safe_parse(data, what)
    if _tag(root) != "SystemStructureDescription":
        raise SSPError(f"{what}: root element is {_tag(root)!r}, expected ssd:SystemStructureDescription")
    sys_el = root.find("ssd:System", NS)
    if sys_el is None:
        raise SSPError(f"{what}: no ssd:System")
    comps: dict[str, ComponentSpec] = {}
    for c in sys_el.findall("ssd:Elements/ssd:Component", NS):
        spec = ComponentSpec(name=c.get("name", ""), source=c.get("source", ""))
        for con in c.findall("ssd:Connectors/ssd:Connector", NS):
            real = con.find("ssc:Real", NS)
            spec.connectors.append(
                Connector(con.get("name", ""), con.get("kind", ""), real.get("unit") if real is not None else None)
            )
        for pb in c.findall("ssd:ParameterBindings/ssd:ParameterBinding", NS):
            if pb.get("source"):
                spec.parameter_sources.append(pb.get("source"))
        comps[spec.name] = spec
    conns = [
        Connection(
            e.get("startElement", ""), e.get("startConnector", ""), e.get("endElement", ""), e.get("endConnector", "")
        )
        for e in sys_el.findall("ssd:Connections/ssd:Connection", NS)
    ]
    system = SystemSpec(name=root.get("name", ""), components=comps, connections=conns)
    de = root.find("ssd:DefaultExperiment", NS)
    if de is not None:
        system.start_time = float(de.get("startTime", 0.0))
        system.stop_time = float(de.get("stopTime", system.stop_time))
        fs = de.find(".//osp:FixedStepAlgorithm", NS)
        if fs is not None and fs.get("baseStepSize"):
            system.step_size = float(fs.get("baseStepSize"))
    cs = sys_el.find(f"ssd:Annotations/ssc:Annotation[@type='{COUPLING_ANNOTATION}']/tf:CouplingSettings", NS)
    if cs is not None:
        system.coupling = dict(cs.attrib)
    return system


@dataclass
class OpenedSSP:
    """An extracted SSP: its folder, system and component parameter sets (merged in binding order)."""

    folder: Path
    system: SystemSpec
    parameters: dict[str, dict[str, Any]]
    _tmp: tempfile.TemporaryDirectory | None = None

    def fmu_path(self, component: str) -> Path:
        return self.folder / self.system.components[component].source

    def close(self) -> None:
        if self._tmp is not None:
            self._tmp.cleanup()
            self._tmp = None


def open_ssp(path: str | Path) -> OpenedSSP:
    """Open an ``.ssp`` archive (or a folder holding ``SystemStructure.ssd``)."""
    path = Path(path)
    if not path.exists():
        raise FileNotFoundError(f"SSP file {str(path)!r} does not exist")
    tmp = None
    if path.is_dir():
        folder = path
    else:
        if not zipfile.is_zipfile(path):
            raise SSPError(f"{path}: not an SSP archive (not a ZIP file)")
        tmp = tempfile.TemporaryDirectory(prefix="thermoflutter_ssp_")
        try:
            folder = safe_extract(path, tmp.name)
        except UnsafeArchiveError as exc:
            tmp.cleanup()
            raise SSPError(str(exc)) from None
    ssd = folder / "SystemStructure.ssd"
    if not ssd.exists():
        raise SSPError(f"{path}: no SystemStructure.ssd at the archive root")
    system = read_ssd(ssd.read_bytes(), f"{path.name}:SystemStructure.ssd")
    params: dict[str, dict[str, Any]] = {}
    for name, comp in system.components.items():
        merged: dict[str, Any] = {}
        for src in comp.parameter_sources:
            p = (folder / src).resolve()
            if folder.resolve() not in p.parents:
                raise SSPError(f"{path.name}: parameter source {src!r} points outside the SSP")
            if not p.exists():
                raise SSPError(f"{path.name}: parameter source {src!r} of component {name!r} is missing")
            merged.update(read_ssv(p.read_bytes(), f"{path.name}:{src}"))
        params[name] = merged
    return OpenedSSP(folder, system, params, tmp)


def pack_ssp(out: str | Path, ssd_text: str, resources: dict[str, Path]) -> Path:
    """Write an ``.ssp`` archive: ``SystemStructure.ssd`` plus ``resources/<name>`` files."""
    out = Path(out)
    out.parent.mkdir(parents=True, exist_ok=True)
    tmp = out.with_suffix(".ssp.tmp")
    with zipfile.ZipFile(tmp, "w", compression=zipfile.ZIP_DEFLATED) as zf:
        zf.writestr("SystemStructure.ssd", ssd_text)
        for arc, src in resources.items():
            zf.write(src, arcname=f"resources/{arc}")
    shutil.move(tmp, out)
    return out
