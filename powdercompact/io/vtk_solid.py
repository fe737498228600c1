"""VTK meshes of the 3D cells: the sphere octant as computed, and the whole sphere mirrored.

The octant is written as it is (hexahedra, H27 as VTK's triquadratic hexahedron); the whole
sphere is the octant reflected in the three symmetry planes (8 copies), with vectors reflected
and the symmetric stress components' signs flipped where a reflection changes them, each copy's
cells renumbered so that they stay right-handed (an odd number of reflections is composed
with a reflection of the reference cell in xi). Fields keep their names: ``displacement``
(n, 3), ``stress`` (e, 6) in the order (xx, yy, zz, xy, yz, xz), scalars unchanged. Written
by io.vtk_frames.write_mesh (atomic).
"""

from __future__ import annotations

import itertools

import meshio
import numpy as np

from powdercompact.elements import get_family

# the stress components (xx, yy, zz, xy, yz, xz): which axes each off-diagonal one pairs
STRESS_AXES = ((0, 0), (1, 1), (2, 2), (0, 1), (1, 2), (0, 2))


def solid_mesh(nodes, displacement, cells, element, point_data, cell_data, field_data,
               deformed=True) -> meshio.Mesh:
    """The octant as a meshio mesh (points X + u when ``deformed``)."""
    points = nodes + displacement if deformed else nodes.copy()
    pd = {"displacement": displacement, **point_data}
    return meshio.Mesh(points, [(get_family(element).meshio_type, cells)], point_data=pd,
                       cell_data={k: [v] for k, v in cell_data.items()}, field_data=field_data)


def _mirror_order(element) -> np.ndarray:
    """Local node permutation p with ref[p[a]] = ref[a] reflected in xi: composed with an odd
    reflection of space it keeps the cell right-handed (det J > 0)."""
    ref = get_family(element).ref_nodes
    target = ref * np.array([-1.0, 1.0, 1.0])
    return np.array([int(np.argmin(np.abs(ref - t).sum(axis=1))) for t in target])


def _reflect(name, values, signs):
    """A field seen in the reflected copy: vectors (n, 3) component-wise, the six stress
    components by the product of their axes' signs, scalars unchanged."""
    v = np.asarray(values, dtype=float)
    if v.ndim == 2 and v.shape[1] == 3:
        return v * signs
    if name == "stress" and v.ndim == 2 and v.shape[1] == 6:
        return v * np.array([signs[i] * signs[j] for i, j in STRESS_AXES])
    return v


def mirrored_sphere(mesh: meshio.Mesh, element) -> meshio.Mesh:
    """The whole sphere: ``mesh`` (an octant, x, y, z >= 0) and its 7 reflections. Nodes on the
    symmetry planes are repeated (one copy per octant), which VTK renders seamlessly."""
    points, cells, pdata, cdata = [], [], {k: [] for k in mesh.point_data}, \
        {k: [] for k in mesh.cell_data}
    octant = mesh.cells[0].data
    n = len(mesh.points)
    for k, signs in enumerate(itertools.product((1.0, -1.0), repeat=3)):
        s = np.array(signs)
        points.append(mesh.points * s)
        order = _mirror_order(element) if np.prod(s) < 0 else np.arange(octant.shape[1])
        cells.append(octant[:, order] + k * n)
        for name, v in mesh.point_data.items():
            pdata[name].append(_reflect(name, v, s))
        for name, v in mesh.cell_data.items():
            cdata[name].append(_reflect(name, v[0], s))
    return meshio.Mesh(np.vstack(points), [(mesh.cells[0].type, np.vstack(cells))],
                       point_data={k: np.concatenate(v) for k, v in pdata.items()},
                       cell_data={k: [np.concatenate(v)] for k, v in cdata.items()},
                       field_data=dict(mesh.field_data))
