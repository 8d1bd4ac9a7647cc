# peer_blender.py: Blender's Skin modifier (B-Mesh) + Subdivision Surface
# modifier on a tree, headless, as a peer of tubetree in run_peers.sh.
#   blender -b --factory-startup --python peer_blender.py -- TREE.swc OUT.obj [LEVELS=2]
# The tree's SWC points become vertices and parent links edges; each vertex
# gets its radius, each tree one root; X symmetry off (its default leaves
# holes).  The evaluated mesh (quads) is exported as OBJ in the tree's
# coordinates (forward Y, up Z: no axis change).  Prints one key=value line; model_s (read, Skin, Subdivision
# Surface) is the time run_peers.sh reports (OBJ export excluded).
import sys
import time

import bpy

argv = sys.argv[sys.argv.index("--") + 1:]
swc, out = argv[0], argv[1]
levels = int(argv[2]) if len(argv) > 2 else 2

t0 = time.perf_counter()
ids, pts, rad, par = {}, [], [], []
with open(swc) as f:
    for line in f:
        line = line.split("#", 1)[0].split()
        if len(line) < 7:
            continue
        ids[int(line[0])] = len(pts)
        pts.append((float(line[2]), float(line[3]), float(line[4])))
        rad.append(float(line[5]))
        par.append(int(line[6]))
edges = [(i, ids[p]) for i, p in enumerate(par) if p != -1]

for ob in list(bpy.data.objects):
    bpy.data.objects.remove(ob, do_unlink=True)
t1 = time.perf_counter()
mesh = bpy.data.meshes.new("tree")
mesh.from_pydata(pts, edges, [])
ob = bpy.data.objects.new("tree", mesh)
bpy.context.scene.collection.objects.link(ob)
skin = ob.modifiers.new("skin", "SKIN")
skin.use_x_symmetry = False
sv = mesh.skin_vertices[0].data
flat = []
for r in rad:
    flat += (r, r)
sv.foreach_set("radius", flat)
sv.foreach_set("use_root", [p == -1 for p in par])
if levels > 0:
    sub = ob.modifiers.new("subsurf", "SUBSURF")
    sub.levels = levels
    sub.render_levels = levels
depsgraph = bpy.context.evaluated_depsgraph_get()
evaluated = bpy.data.meshes.new_from_object(ob.evaluated_get(depsgraph))
t2 = time.perf_counter()
result = bpy.data.objects.new("surface", evaluated)
bpy.context.scene.collection.objects.link(result)
bpy.data.objects.remove(ob, do_unlink=True)
for o in bpy.context.scene.objects:
    o.select_set(o == result)
bpy.context.view_layer.objects.active = result
bpy.ops.wm.obj_export(filepath=out, export_selected_objects=True, apply_modifiers=False,
                      export_triangulated_mesh=False, export_normals=False, export_uv=False,
                      export_materials=False, forward_axis='Y', up_axis='Z')
t3 = time.perf_counter()
print("BLENDER_PEER nodes=%d faces=%d read_s=%.3f skin_subsurf_s=%.3f export_s=%.3f model_s=%.3f"
      % (len(pts), len(evaluated.polygons), t1 - t0, t2 - t1, t3 - t2, t2 - t0))
