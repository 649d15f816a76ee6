# SPDX-License-Identifier: GPL-3.0-or-later
"""Readers for what wetshear writes for ParaView, independent of the C++ writer: VTK XML
with appended raw data (UInt64 block headers) and XDMF sidecars. Used by the tests."""
import re
import xml.etree.ElementTree as ET

import numpy as np

VTK_TYPES = {"Float64": np.float64, "Int64": np.int64, "Int32": np.int32, "UInt32": np.uint32, "UInt8": np.uint8}


def read_vtk_xml(path):
    """{array name: numpy array (n, components)} of a .vtu/.vtp/.vts with appended raw data,
    plus the XML tree; arrays in Points get the key 'Points'."""
    raw = open(path, "rb").read()
    start = raw.index(b'<AppendedData encoding="raw">')
    blob_at = raw.index(b"_", start) + 1
    xml_text = raw[:start].decode() + "</VTKFile>"
    root = ET.fromstring(xml_text)
    header = root.attrib
    assert header.get("header_type") == "UInt64" and header.get("byte_order") == "LittleEndian", header
    arrays = {}
    for parent in root.iter():
        for da in parent.findall("DataArray"):
            assert da.get("format") == "appended", f"{path}: {da.get('Name')} is not binary"
            off = blob_at + int(da.get("offset"))
            nbytes = int(np.frombuffer(raw[off:off + 8], np.uint64)[0])
            v = np.frombuffer(raw[off + 8:off + 8 + nbytes], VTK_TYPES[da.get("type")])
            ncomp = int(da.get("NumberOfComponents", "1"))
            key = "Points" if parent.tag == "Points" else da.get("Name")
            arrays[key] = v.reshape(-1, ncomp) if ncomp > 1 else v
    return arrays, root


def read_pvd(path):
    """[(time, part, file)] of a .pvd index."""
    root = ET.parse(path).getroot()
    return [(float(d.get("timestep")), int(d.get("part", "0")), d.get("file")) for d in root.iter("DataSet")]


def read_xdmf(path):
    """The grid of an XDMF sidecar: topology dims, point coordinates (N, 3) and, per
    attribute, (hdf5 file, dataset path, dims)."""
    root = ET.parse(path).getroot()
    grid = root.find("Domain/Grid")
    topo = grid.find("Topology")
    dims = tuple(int(x) for x in topo.get("Dimensions").split())
    geo = grid.find("Geometry")
    assert geo.get("GeometryType") == "XYZ", geo.attrib
    item = geo.find("DataItem")
    pts = np.array(item.text.split(), float).reshape(-1, 3)
    attrs = {}
    for a in grid.findall("Attribute"):
        di = a.find("DataItem")
        file, ds = di.text.strip().split(":", 1)
        attrs[a.get("Name")] = (file, ds, tuple(int(x) for x in di.get("Dimensions").split()))
    info = {i.get("Name"): i.get("Value") for i in root.iter("Information")}
    return {"topology": topo.get("TopologyType"), "dims": dims, "points": pts, "attributes": attrs, "info": info}


def provenance_comment(path):
    head = open(path, "rb").read(600).decode(errors="replace")
    m = re.search(r"<!-- (wetshear [^>]*?) -->", head)
    return m.group(1) if m else None
