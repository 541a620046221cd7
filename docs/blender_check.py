"""Import romkit's result.bvh into Blender (bpy) with every import option at its default.

Checks the frame range, the scene frame rate, the figure's height and that the
winning wrist and elbow are where result.json says (axes converted), and renders
docs/figures/blender_mug.png. Run with a Python that has `bpy` (pip install bpy):

    romkit grasp mocap_samples/scenes/mug.yaml -o out/mug
    python docs/blender_check.py out/mug docs/figures/blender_mug.png
"""
import json, sys
from pathlib import Path
import bpy
from mathutils import Vector

out = Path(sys.argv[1]); render = sys.argv[2] if len(sys.argv) > 2 else None
res = json.loads((out / "result.json").read_text())
bpy.ops.wm.read_factory_settings(use_empty=True)
scene = bpy.context.scene
print("scene fps before import", scene.render.fps, scene.render.fps_base)
bpy.ops.import_anim.bvh(filepath=str(out / "result.bvh"))  # every option at its default
arm = next(o for o in scene.objects if o.type == "ARMATURE")
act = arm.animation_data.action
f0, f1 = act.frame_range
print("frames", f0, f1, "scene fps", scene.render.fps)
side = res["arm"].capitalize()
names = [b.name for b in arm.pose.bones]
hand = next(n for n in names if n.endswith(f"{side}Hand") or n.endswith(f"{side}_Hand") or n == f"{side}Hand")
fore = next(n for n in names if "ForeArm" in n and n.startswith(side))
scene.frame_set(int(f1))
dg = bpy.context.evaluated_depsgraph_get()
pb = arm.pose.bones
wrist = arm.matrix_world @ pb[hand].head
elbow = arm.matrix_world @ pb[fore].head
# romkit world (Y up, facing +Z) -> Blender (Z up): (x, y, z) -> (x, -z, y)
def b(v): return Vector((v[0], -v[2], v[1]))
zs = []
for p in pb:
    zs += [(arm.matrix_world @ p.head).z, (arm.matrix_world @ p.tail).z]
print("figure height (bone heads/tails z range) %.3f m" % (max(zs) - min(zs)))
print("wrist blender", tuple(round(x, 4) for x in wrist), "expected", tuple(round(x, 4) for x in b(res["winner"]["wrist"])))
print("wrist error %.2e m, elbow error %.2e m" % ((wrist - b(res["winner"]["wrist"])).length, (elbow - b(res["winner"]["elbow"])).length))
if render:
    import math
    # camera and light; a sun and a workbench render (no GPU needed)
    bpy.ops.object.camera_add(location=(-3.0, -1.9, 1.6))
    cam = bpy.context.object
    target = Vector((-0.1, -0.15, 0.85))
    cam.rotation_euler = (target - cam.location).to_track_quat("-Z", "Y").to_euler()
    scene.camera = cam
    o = res["grasp"]
    bpy.ops.mesh.primitive_plane_add(size=3, location=(0, 0, 0))
    bpy.ops.object.light_add(type="SUN", location=(0, 0, 5))
    # the grasped object (mug: a cylinder, axis along world Y = Blender Z)
    # the mug of mocap_samples/scenes/mug.yaml (centre (-0.20, 1.00, 0.30) m, radius 0.04, height 0.10)
    bpy.ops.mesh.primitive_cylinder_add(radius=0.04, depth=0.10, location=b((-0.20, 1.00, 0.30)))
    bpy.context.object.color = (0.9, 0.5, 0.1, 1)
    # and a counter under it (top at 0.95 m)
    bpy.ops.mesh.primitive_cube_add(size=1, location=b((-0.20, 0.475, 0.36)), scale=(0.35, 0.2, 0.95))
    bpy.context.object.color = (0.6, 0.6, 0.65, 1)
    # the armature's bones at the last frame as capsule-like cylinders (armatures do not render)
    for pbone in pb:
        if pbone.parent is None:
            continue
        h, t = arm.matrix_world @ pbone.parent.head, arm.matrix_world @ pbone.head
        d = t - h
        if d.length < 1e-6:
            continue
        bpy.ops.mesh.primitive_cylinder_add(radius=0.018, depth=d.length, location=(h + t) / 2)
        c = bpy.context.object
        c.rotation_euler = d.to_track_quat("Z", "Y").to_euler()
        c.color = (0.25, 0.45, 0.8, 1)
        bpy.ops.mesh.primitive_uv_sphere_add(radius=0.026, location=t)
        bpy.context.object.color = (0.15, 0.2, 0.35, 1)
    scene.render.engine = "BLENDER_WORKBENCH"
    scene.display.shading.light = "STUDIO"
    scene.display.shading.color_type = "OBJECT"
    scene.display.shading.show_shadows = True
    arm.show_in_front = True
    arm.data.display_type = "OCTAHEDRAL"
    scene.render.resolution_x, scene.render.resolution_y = 800, 600
    scene.render.filepath = render
    bpy.ops.render.render(write_still=True)
    print("rendered", render)
