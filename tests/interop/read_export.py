"""Reads a screenflow export with the viewers' own readers and prints what they see as JSON.

usage: read_export.py ovito EXPORT_DIR | paraview EXPORT_DIR

ovito: OVITO's Python module imports particles.dump (every frame) and the deck's VTP sequence.
paraview: PyVista's PVDReader reads run.pvd and VTK's XML readers (ParaView's) every VTP it lists; the
deck's top face (surface == 0) is cut out, its boundary edges split into connected loops (one
per opening, one around the deck) and its area summed.
"""
import json
import sys


def ovito_frames(export_dir):
    from ovito.io import import_file

    pipeline = import_file(f"{export_dir}/particles.dump")
    frames = []
    for n in range(pipeline.source.num_frames):
        data = pipeline.compute(n)
        p = data.particles
        frame = {
            "time_s": float(data.attributes.get("Time", float("nan"))),
            "timestep": int(data.attributes["Timestep"]),
            "count": int(p.count),
            "id": [int(i) for i in p["Particle Identifier"]],
            "body": [int(i) for i in p["Molecule Identifier"]],
            "type": [int(t) for t in p["Particle Type"]],
            "position": [[float(c) for c in r] for r in p["Position"]],
            "radius": [float(r) for r in p["Radius"]],
            "properties": sorted(p.keys()),
        }
        if "Orientation" in p:
            frame["orientation"] = [[float(c) for c in q] for q in p["Orientation"]]
        frames.append(frame)
    deck = import_file(f"{export_dir}/deck/deck_*.vtp", input_format="vtk/vtp/mesh")
    return {"frames": frames, "deck_frames": deck.source.num_frames}


def polydata(path):
    import vtk

    reader = vtk.vtkXMLPolyDataReader()
    reader.SetFileName(path)
    reader.Update()
    if reader.GetErrorCode() != 0:
        raise RuntimeError(f"{path}: VTK error {reader.GetErrorCode()}")
    return reader.GetOutput()


def top_face(deck):
    """Loops of the top face's boundary and its area."""
    import vtk

    threshold = vtk.vtkThreshold()
    threshold.SetInputData(deck)
    threshold.SetInputArrayToProcess(0, 0, 0, vtk.vtkDataObject.FIELD_ASSOCIATION_CELLS, "surface")
    threshold.SetLowerThreshold(-0.5)
    threshold.SetUpperThreshold(0.5)
    surface = vtk.vtkGeometryFilter()
    surface.SetInputConnection(threshold.GetOutputPort())
    edges = vtk.vtkFeatureEdges()
    edges.SetInputConnection(surface.GetOutputPort())
    edges.BoundaryEdgesOn()
    edges.FeatureEdgesOff()
    edges.ManifoldEdgesOff()
    edges.NonManifoldEdgesOff()
    loops = vtk.vtkPolyDataConnectivityFilter()
    loops.SetInputConnection(edges.GetOutputPort())
    loops.SetExtractionModeToAllRegions()
    loops.Update()
    sizes = vtk.vtkCellSizeFilter()
    sizes.SetInputConnection(surface.GetOutputPort())
    sizes.ComputeAreaOn()
    sizes.Update()
    areas = sizes.GetOutput().GetCellData().GetArray("Area")
    top = surface.GetOutput()
    zs = [top.GetPoint(i)[2] for i in range(top.GetNumberOfPoints())]
    return {
        "loops": loops.GetNumberOfExtractedRegions(),
        "area_m2": sum(areas.GetValue(i) for i in range(areas.GetNumberOfTuples())),
        "z_min": min(zs),
        "z_max": max(zs),
    }


def paraview_frames(export_dir):
    """The collection read by PyVista's PVDReader (VTK has no reader of .pvd outside ParaView;
    PyVista lists the data sets and reads each with VTK's XML readers, ParaView's own)."""
    import pyvista

    reader = pyvista.PVDReader(f"{export_dir}/run.pvd")
    out = {"times": [float(t) for t in reader.time_values], "particles": [], "deck": []}
    for t in reader.time_values:
        reader.set_active_time_value(t)
        blocks = reader.read()
        particles = blocks[0]
        out["particles"].append(
            {
                "time_s": float(t),
                "count": int(particles.n_points),
                "verts": int(particles.GetNumberOfVerts()),
                "position": particles.points.tolist(),
                "arrays": sorted(particles.point_data.keys()),
                "radius": particles.point_data["radius_m"].tolist(),
                "id": [int(v) for v in particles.point_data["id"]],
                "size_class": [int(v) for v in particles.point_data["size_class"]],
            }
        )
        if len(blocks) > 1:
            face = top_face(blocks[1])
            face["time_s"] = float(t)
            out["deck"].append(face)
    return out


if __name__ == "__main__":
    viewer, export_dir = sys.argv[1], sys.argv[2]
    result = ovito_frames(export_dir) if viewer == "ovito" else paraview_frames(export_dir)
    json.dump(result, sys.stdout)
