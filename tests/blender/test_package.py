# Packaging and registration:
#   build/hqd_uv.zip has one top-level folder hqd_uv/ with the add-on, blender_manifest.toml and
#   the bundled module hqd/ with the shared libraries it needs (what Preferences > Install needs in 3.x, and what a 4.2+ extension
#   install accepts: Blender's pkg_zipfile_detect_subdir_or_none finds a manifest in a single
#   top-level folder); the manifest has the fields the 4.2 schema 1.0.0 requires and the
#   version of bl_info;
#   a legacy install of the zip (Preferences > Install, in a child Blender with its own user
#   scripts folder) enables and exposes the operators;
#   register / unregister / register leaves no class behind;
#   without the native module, the add-on still registers, says why, and the operators' poll
#   is False with that reason.

import os
import shutil
import subprocess
import sys
import tomllib
import zipfile

import bpy

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import common  # noqa: E402

addon = common.load_addon()
checks = common.Checks()
tmp = common.tmpdir()
ZIP = os.path.join(common.build_dir(), "hqd_uv.zip")
CLASSES = ("HQD_OT_parameterize", "HQD_OT_refresh_loops", "HQD_OT_select_automatic_loops",
           "HQD_OT_select_loop", "HQD_OT_preview", "HQD_PT_main", "HQD_PT_solver", "HQD_UL_loops")


def zip_layout():
    assert os.path.isfile(ZIP), "no %s: build the target hqd_addon" % ZIP
    names = zipfile.ZipFile(ZIP).namelist()
    files = [n for n in names if not n.endswith("/")]
    assert all(n.startswith("hqd_uv/") for n in names), [n for n in names if not n.startswith("hqd_uv/")]
    for need in ("__init__.py", "operators.py", "panels.py", "props.py", "meshdata.py", "native.py",
                 "preview.py", "headless.py", "blender_manifest.toml", "hqd/__init__.py"):
        assert "hqd_uv/" + need in files, need
    assert any(n.startswith("hqd_uv/hqd/_native") and n.endswith(".so") for n in files)
    assert "hqd_uv/hqd/libhqd_c.so" in files and "hqd_uv/hqd/_cnative.py" in files and "hqd_uv/hqd/_args.py" in files
    assert not any("__pycache__" in n or n.endswith(".pyc") for n in names)
    # Blender 4.2's rule: the manifest at the root, or in exactly one top-level folder.
    manifests = [n for n in files if n.endswith("/blender_manifest.toml") and n.count("/") == 1]
    assert manifests == ["hqd_uv/blender_manifest.toml"], manifests


# The C and C++ runtime the zip relies on the system for (glibc, libstdc++, libgcc_s).
RUNTIME = ("linux-vdso.so", "ld-linux", "libc.so", "libm.so", "libdl.so", "libpthread.so",
           "librt.so", "libstdc++.so", "libgcc_s.so")


def bundled_libraries():
    """Every other shared library the module needs, directly or through another, is in the
    zip and is the one the loader picks (ldd on an unpacked copy), so the add-on loads on a
    system without OpenMesh, SuiteSparse, METIS or LAPACK."""
    where = os.path.join(tmp, "unpacked")
    zipfile.ZipFile(ZIP).extractall(where)
    pkg = os.path.join(where, "hqd_uv", "hqd")
    module = [n for n in os.listdir(pkg) if n.startswith("_native") and n.endswith(".so")][0]
    for lib in (module, "libhqd_c.so"):
        out = subprocess.run(["ldd", os.path.join(pkg, lib)], stdout=subprocess.PIPE,
                             stderr=subprocess.STDOUT, text=True, check=True).stdout
        bundled = 0
        for line in out.splitlines():
            name = os.path.basename(line.split()[0])
            assert "not found" not in line, line
            if name.startswith(RUNTIME):
                continue
            path = line.split("=>")[1].split("(")[0].strip()
            assert os.path.dirname(os.path.realpath(path)) == os.path.realpath(pkg), line
            bundled += 1
        assert bundled >= 3, out      # at least OpenMesh, METIS, CHOLMOD


def manifest_fields():
    with zipfile.ZipFile(ZIP) as z:
        m = tomllib.loads(z.read("hqd_uv/blender_manifest.toml").decode())
    assert m["schema_version"] == "1.0.0"
    assert m["id"] == "hqd_uv" and m["type"] == "add-on"
    assert m["blender_version_min"] == "4.2.0"
    assert m["license"] == ["SPDX:GPL-3.0-or-later"] and m["platforms"] == ["linux-x64"]
    for key in ("name", "tagline", "maintainer", "version"):
        assert isinstance(m[key], str) and m[key], key
    # 4.2's validator: tagline and permission reasons at most 64 characters, not ending in
    # punctuation; permissions a table of reasons.
    assert len(m["tagline"]) <= 64 and m["tagline"][-1] not in ".!?,;:", m["tagline"]
    assert set(m["permissions"]) == {"files"}, m["permissions"]
    for reason in m["permissions"].values():
        assert 0 < len(reason) <= 64 and reason[-1] not in ".!?,;:", reason
    assert tuple(int(x) for x in m["version"].split(".")) == addon.bl_info["version"]


def legacy_install():
    scripts = os.path.join(tmp, "user_scripts")
    os.makedirs(scripts)
    code = ("import bpy, sys\n"
            "bpy.ops.preferences.addon_install(filepath=%r)\n"
            "bpy.ops.preferences.addon_enable(module='hqd_uv')\n"
            "import hqd_uv\n"
            "assert hqd_uv.native.available(), hqd_uv.native.error\n"
            "assert 'hqd_uv/hqd' in hqd_uv.native.origin.replace('\\\\', '/'), hqd_uv.native.origin\n"
            "bpy.ops.mesh.primitive_torus_add()\n"
            "assert bpy.ops.hqd.parameterize.poll()\n"
            "print('INSTALLED', hqd_uv.__file__)\n" % ZIP)
    env = dict(os.environ, BLENDER_USER_SCRIPTS=scripts)
    p = subprocess.run([bpy.app.binary_path, "-b", "--factory-startup", "--python-exit-code", "1",
                        "--python-expr", code], env=env, stdout=subprocess.PIPE,
                       stderr=subprocess.STDOUT, text=True, timeout=120)
    assert p.returncode == 0 and "INSTALLED" in p.stdout, p.stdout[-3000:]
    line = [l for l in p.stdout.splitlines() if l.startswith("INSTALLED")][0]
    assert line.split()[1].startswith(scripts), line
    assert os.path.isfile(os.path.join(scripts, "addons", "hqd_uv", "blender_manifest.toml"))


def _menu_funcs():
    draw = bpy.types.VIEW3D_MT_uv_map.draw
    return list(getattr(draw, "_draw_funcs", []))


def re_register():
    addon.unregister()
    left = [c for c in CLASSES if hasattr(bpy.types, c)]
    assert not left, left
    assert not hasattr(bpy.types.Scene, "hqd_settings")
    assert addon.panels.menu_func not in _menu_funcs()
    addon.register()
    assert all(hasattr(bpy.types, c) for c in CLASSES)
    assert addon.panels.menu_func in _menu_funcs(), "no entry in the UV menu"
    common.clear_scene()
    bpy.ops.mesh.primitive_torus_add()
    assert bpy.ops.hqd.parameterize.poll()


def without_module():
    src = os.path.join(common.build_dir(), "addon", "hqd_uv")
    dst = os.path.join(tmp, "bare", "hqd_uv")
    os.makedirs(dst)
    for name in os.listdir(src):
        if name.endswith(".py"):
            shutil.copy(os.path.join(src, name), dst)
    code = ("import sys, bpy\n"
            "sys.path = [p for p in sys.path if not __import__('os').path.isdir(p + '/hqd')]\n"
            "sys.path.insert(0, %r)\n"
            "import hqd_uv\n"
            "hqd_uv.register()\n"
            "assert not hqd_uv.native.available()\n"
            "print('REASON', hqd_uv.native.error)\n"
            "bpy.ops.mesh.primitive_torus_add()\n"
            "assert not bpy.ops.hqd.parameterize.poll()\n"
            "assert not bpy.ops.hqd.select_automatic_loops.poll()\n"
            "assert bpy.ops.hqd.preview.poll()\n"
            "try:\n"
            "    bpy.ops.hqd.parameterize()\n"
            "except RuntimeError as ex:\n"
            "    print('POLL', ex)\n"
            "hqd_uv.unregister()\n" % os.path.dirname(dst))
    env = {k: v for k, v in os.environ.items() if k != "PYTHONPATH"}
    p = subprocess.run([bpy.app.binary_path, "-b", "--factory-startup", "--python-exit-code", "1",
                        "--python-expr", code], env=env, stdout=subprocess.PIPE,
                       stderr=subprocess.STDOUT, text=True, timeout=120)
    assert p.returncode == 0, p.stdout[-3000:]
    reason = [l for l in p.stdout.splitlines() if l.startswith("REASON")]
    assert reason and "not bundled" in reason[0], p.stdout[-2000:]
    print("   " + reason[0])
    poll = [l for l in p.stdout.splitlines() if l.startswith("POLL")]
    assert poll, p.stdout[-2000:]
    print("   " + poll[0])


def without_compiled_module():
    """The zip on a Python the compiled module was not built for (Blender 5.1+ runs 3.13): with
    _native*.so gone, the same library loads through libhqd_c.so (ctypes) and parameterizes."""
    where = os.path.join(tmp, "no_native")
    zipfile.ZipFile(ZIP).extractall(where)
    pkg = os.path.join(where, "hqd_uv", "hqd")
    for n in os.listdir(pkg):
        if n.startswith("_native"):
            os.remove(os.path.join(pkg, n))
    scripts = os.path.join(tmp, "no_native_scripts", "addons")
    os.makedirs(os.path.dirname(scripts))
    shutil.move(where, scripts)
    code = ("import bpy\n"
            "bpy.ops.preferences.addon_enable(module='hqd_uv')\n"
            "import hqd_uv\n"
            "assert hqd_uv.native.available(), hqd_uv.native.error\n"
            "assert hqd_uv.native.module.BACKEND == 'ctypes', hqd_uv.native.module.BACKEND\n"
            "bpy.ops.mesh.primitive_torus_add()\n"
            "assert bpy.ops.hqd.parameterize() == {'FINISHED'}\n"
            "me = bpy.context.object.data\n"
            "assert me.uv_layers.active.name == 'HQD'\n"
            "print('CTYPES', len(me.polygons), 'faces')\n")
    env = dict(os.environ, BLENDER_USER_SCRIPTS=os.path.dirname(scripts))
    env.pop("HQD_BACKEND", None)
    p = subprocess.run([bpy.app.binary_path, "-b", "--factory-startup", "--python-exit-code", "1",
                        "--python-expr", code], env=env, stdout=subprocess.PIPE,
                       stderr=subprocess.STDOUT, text=True, timeout=300)
    assert p.returncode == 0 and "CTYPES" in p.stdout, p.stdout[-3000:]


checks.run("zip layout", zip_layout)
checks.run("bundled shared libraries", bundled_libraries)
checks.run("manifest", manifest_fields)
checks.run("without the compiled module (ctypes)", without_compiled_module)
checks.run("legacy install of the zip", legacy_install)
checks.run("unregister and register again", re_register)
checks.run("without the native module", without_module)
checks.finish()
