"""Loads a lamella PLY sequence into Blender as an animation.

    blender --python tools/blender_load_films.py -- OUTPUT/NAME_ply/index.csv
    blender -b --python tools/blender_load_films.py -- OUTPUT/NAME_ply/index.csv --report

lamella writes one PLY per output step (Output/Formats = ply) and an
index.csv ("step,time,file") beside them. This script reads every file of
the index (with its own reader, so it does not depend on which vertex
properties a Blender version's PLY importer keeps), makes one object per
step in a collection "lamella NAME", and keys their visibility so that
scene frame k shows step k of the index. Each mesh carries

  - the point attribute "thickness_nm" (float), and
  - the colour attribute "film_colour" (the interference colour at normal
    incidence that lamella computed, sRGB bytes),

and all share the material "lamella film": a Principled BSDF that, in
Blender 4.2 and later, takes its "Thin Film Thickness" from thickness_nm
(so Cycles and EEVEE make the interference themselves, at every angle,
with IOR 1.33 for the film) on a clear transmissive base; in older
versions, which have no thin-film input, the base colour is film_colour.

Options after "--": --frame-start N (default 1), --report (print each
step's vertex count and thickness range as Blender holds them, one line
per object, what Blender's own PLY importer makes of the first file,
then "blender_load_films: OK"), --save FILE.blend.
Tested with Blender 3.4.1 (Debian 12: tools/run blender-check); the
thin-film branch follows the 4.2 Python API and is untested here.
"""
import csv
import os
import struct
import sys

import bpy

TYPES = {"char": "b", "uchar": "B", "short": "h", "ushort": "H", "int": "i", "uint": "I",
         "float": "f", "double": "d", "int8": "b", "uint8": "B", "int16": "h", "uint16": "H",
         "int32": "i", "uint32": "I", "float32": "f", "float64": "d"}


def read_ply(path):
    """(vertex property names, vertex rows, triangles) of an ASCII or
    binary little-endian PLY with a vertex and a face element."""
    with open(path, "rb") as f:
        if f.readline().strip() != b"ply":
            raise ValueError(path + ": not a PLY file")
        fmt, elements = None, []
        while True:
            words = f.readline().decode("ascii").split()
            if not words or words[0] in ("comment", "obj_info"):
                continue
            if words[0] == "end_header":
                break
            if words[0] == "format":
                fmt = words[1]
            elif words[0] == "element":
                elements.append((words[1], int(words[2]), []))
            elif words[0] == "property":
                elements[-1][2].append(words[1:])
        body = f.read()
    if fmt not in ("ascii", "binary_little_endian"):
        raise ValueError(path + ": format " + str(fmt) + " is not read here")
    tokens = body.split() if fmt == "ascii" else None
    pos, result = 0, {}
    for name, count, props in elements:
        rows = []
        for _ in range(count):
            row = []
            for p in props:
                if p[0] == "list":
                    if tokens is not None:
                        n = int(tokens[pos])
                        row.append([int(t) for t in tokens[pos + 1:pos + 1 + n]])
                        pos += 1 + n
                    else:
                        (n,) = struct.unpack_from("<" + TYPES[p[1]], body, pos)
                        pos += struct.calcsize(TYPES[p[1]])
                        row.append(list(struct.unpack_from("<%d%s" % (n, TYPES[p[2]]), body, pos)))
                        pos += n * struct.calcsize(TYPES[p[2]])
                elif tokens is not None:
                    row.append(float(tokens[pos]))
                    pos += 1
                else:
                    (v,) = struct.unpack_from("<" + TYPES[p[0]], body, pos)
                    pos += struct.calcsize(TYPES[p[0]])
                    row.append(v)
            rows.append(row)
        result[name] = ([p[-1] for p in props], rows)
    names, vertices = result["vertex"]
    return names, vertices, [row[0] for row in result["face"][1]]


def film_material():
    material = bpy.data.materials.get("lamella film") or bpy.data.materials.new("lamella film")
    material.use_nodes = True
    nodes, links = material.node_tree.nodes, material.node_tree.links
    bsdf = next(n for n in nodes if n.type == "BSDF_PRINCIPLED")
    if "Thin Film Thickness" in bsdf.inputs:  # Blender 4.2 and later
        thickness = nodes.new("ShaderNodeAttribute")
        thickness.attribute_name = "thickness_nm"
        links.new(thickness.outputs["Fac"], bsdf.inputs["Thin Film Thickness"])
        bsdf.inputs["Thin Film IOR"].default_value = 1.33
        bsdf.inputs["Base Color"].default_value = (1, 1, 1, 1)
        bsdf.inputs["Transmission Weight"].default_value = 1.0
        bsdf.inputs["Roughness"].default_value = 0.0
        bsdf.inputs["IOR"].default_value = 1.0  # a film has air on both sides
    else:
        colour = nodes.new("ShaderNodeVertexColor")
        colour.layer_name = "film_colour"
        links.new(colour.outputs["Color"], bsdf.inputs["Base Color"])
    return material


def load(index_file, frame_start):
    folder = os.path.dirname(os.path.abspath(index_file))
    with open(index_file) as f:
        entries = list(csv.DictReader(f))
    if not entries:
        raise ValueError(index_file + ": lists no files")
    name = os.path.basename(folder)
    collection = bpy.data.collections.new("lamella " + name)
    bpy.context.scene.collection.children.link(collection)
    material = film_material()
    objects = []
    for k, entry in enumerate(entries):
        names, vertices, faces = read_ply(os.path.join(folder, entry["file"]))
        x, y, z, h = (names.index(c) for c in ("x", "y", "z", "thickness_nm"))
        mesh = bpy.data.meshes.new(os.path.splitext(entry["file"])[0])
        mesh.from_pydata([(v[x], v[y], v[z]) for v in vertices], [], faces)
        thickness = mesh.attributes.new("thickness_nm", "FLOAT", "POINT")
        thickness.data.foreach_set("value", [v[h] for v in vertices])
        if all(c in names for c in ("red", "green", "blue")):
            r, g, b = (names.index(c) for c in ("red", "green", "blue"))
            colour = mesh.color_attributes.new("film_colour", "BYTE_COLOR", "POINT")
            flat = []
            for v in vertices:
                flat += [v[r] / 255, v[g] / 255, v[b] / 255, 1.0]
            colour.data.foreach_set("color_srgb" if hasattr(colour.data[0], "color_srgb") else "color", flat)
        mesh.materials.append(material)
        mesh.update()
        obj = bpy.data.objects.new(mesh.name, mesh)
        obj["lamella_step"] = int(entry["step"])
        obj["lamella_time_s"] = float(entry["time"])
        collection.objects.link(obj)
        # Visible on its own frame only.
        frame = frame_start + k
        for at, hidden in ((frame - 1, True), (frame, False), (frame + 1, True)):
            if at < frame_start and hidden:
                continue
            obj.hide_render = obj.hide_viewport = hidden
            obj.keyframe_insert("hide_render", frame=at)
            obj.keyframe_insert("hide_viewport", frame=at)
        for curve in obj.animation_data.action.fcurves:
            for point in curve.keyframe_points:
                point.interpolation = "CONSTANT"
        objects.append(obj)
    scene = bpy.context.scene
    scene.frame_start, scene.frame_end = frame_start, frame_start + len(entries) - 1
    return objects


def main():
    argv = sys.argv[sys.argv.index("--") + 1:] if "--" in sys.argv else []
    if not argv or argv[0].startswith("-"):
        print(__doc__)
        sys.exit(1)
    frame_start = int(argv[argv.index("--frame-start") + 1]) if "--frame-start" in argv else 1
    objects = load(argv[0], frame_start)
    if "--report" in argv:
        for obj in objects:
            values = [0.0] * len(obj.data.vertices)
            obj.data.attributes["thickness_nm"].data.foreach_get("value", values)
            print("blender_load_films: %s step %d t %.9g: %d vertices, %d faces, thickness_nm %.9g..%.9g"
                  % (obj.name, obj["lamella_step"], obj["lamella_time_s"], len(obj.data.vertices),
                     len(obj.data.polygons), min(values), max(values)))
        scene = bpy.context.scene
        for frame in range(scene.frame_start, scene.frame_end + 1):
            scene.frame_set(frame)
            shown = [o.name for o in objects if not o.hide_render]
            if shown != [objects[frame - scene.frame_start].name]:
                raise RuntimeError("frame %d shows %s" % (frame, shown))
        print("blender_load_films: frames %d..%d show one step each" % (scene.frame_start, scene.frame_end))
        # The first file through Blender's own PLY importer too: what it
        # keeps of the vertex properties depends on the version.
        first = os.path.join(os.path.dirname(os.path.abspath(argv[0])), objects[0].name + ".ply")
        before = set(bpy.data.objects)
        try:
            bpy.ops.wm.ply_import(filepath=first)  # Blender 3.6 and later
        except AttributeError:
            bpy.ops.import_mesh.ply(filepath=first)
        imported = [o for o in bpy.data.objects if o not in before][0].data
        print("blender_load_films: Blender's PLY importer: %d vertices, %d faces, attributes %s"
              % (len(imported.vertices), len(imported.polygons),
                 ", ".join(sorted(a.name for a in imported.attributes if not a.name.startswith(".")))))
        print("blender_load_films: OK")
    if "--save" in argv:
        bpy.ops.wm.save_as_mainfile(filepath=os.path.abspath(argv[argv.index("--save") + 1]))


main()
