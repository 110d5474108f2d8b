"""The command line's grammar: every command, its options and its help, as a table."""

from __future__ import annotations

import argparse
import difflib
import re

from .. import __version__
from ..errors import InputError

__all__ = ["OUTPUTS", "UsageError", "build_parser", "protect_vectors", "move_global_options", "split_batch_options", "EXIT_OK", "EXIT_BAD_INPUT", "EXIT_INTERNAL",
           "EXIT_NOT_RECOGNISED"]

EXIT_OK, EXIT_BAD_INPUT, EXIT_INTERNAL, EXIT_NOT_RECOGNISED = 0, 2, 3, 4

EPILOG_EXIT = """exit status:
  0  done
  2  bad input: arguments, a knowledge file, a scene, a number (one message, no traceback)
  3  internal error (a bug; run again with --debug and report it)
  4  not recognised: valid input whose step no task model covers, with no free
     grasp, with interpenetrating objects, or whose program cuts into something;
     with simulate, a step whose execution did not repeat what was observed"""

MAIN_HELP = """\
Assembly Plan from Observation: a knowledge base of assembly relations, task
models and motion macros, and the tools to query and check it.

examples:
  apo-kb demo                                   the built-in example
  apo-kb transitions                            the procedure tree
  apo-kb transitions --from 3d-s --to 3d-e      every path between two relations
  apo-kb models s-to-d-curved                   one task model with its slots
  apo-kb classify 1,0,0 -1,0,0 0,1,0 0,-1,0     the relation of contact normals
  apo-kb validate my_models/                    check your own YAML
  apo-kb init my_kb                             copy the shipped knowledge to edit
"""

_BAR = "scenes/papers/000_bar"

#: name -> (help, description, examples, arguments); each argument is
#: (flags, keyword arguments of add_argument).
COMMANDS = {
    "transitions": (
        "the procedure tree and the paths between relations",
        "Print the procedure tree built from the task models, or every path of\n"
        "task models between two relations. --derive computes the tree from\n"
        "001's disassembly criteria and says whether the planar models' tree\n"
        "equals it.",
        ["apo-kb transitions", "apo-kb transitions --from 3d-s --to 3d-e",
         "apo-kb transitions --from s --to h --family planar --json",
         "apo-kb transitions --format dot | dot -Tsvg > tree.svg",
         "apo-kb transitions --derive --json"],
        [(("--from",), dict(dest="start", metavar="REL", help="start relation (3d-s or s); alone: what is reachable")),
         (("--to",), dict(dest="goal", metavar="REL", help="end relation")),
         (("--family",), dict(action="append", choices=["planar", "curved", "mechanical"],
                              help="use only models of this family (repeatable)")),
         (("--format",), dict(choices=["text", "dot", "json", "svg"], default=None,
                              help="output format (default text; --json is --format json; svg draws it)")),
         (("--derive",), dict(action="store_true",
                              help="derive the tree from 001's disassembly criteria and compare it with the "
                                   "planar task models' tree"))]),
    "models": (
        "list the task models, or show one",
        "List the task models, or show one with its conditions, slots and formulas\n"
        "and the steps of its macro.",
        ["apo-kb models", "apo-kb models s-to-d-curved", "apo-kb models --json"],
        [(("model",), dict(nargs="?", metavar="ID", help="a task model id"))]),
    "classify": (
        "the assembly relation of contact normals",
        "Classify contact normals (environment to manipulated object) into one of\n"
        "the ten assembly relations and print its admissible region.",
        ["apo-kb classify 0,0,1                       3d-a: a block on a table",
         "apo-kb classify 1,0,0 -1,0,0 0,0,1          3d-d: a block in a U-channel",
         "apo-kb classify 1,0,0 -1,0,0 0,1,0 0,-1,0   3d-e: a peg through a hole",
         "apo-kb classify --tolerance 3 0,0,1 0.05,0,1 --json"],
        [(("normals",), dict(nargs="*", metavar="X,Y,Z", help="contact normals")),
         (("--no-contact",), dict(action="store_true", help="no contact at all: the free relation 3d-s")),
         (("--tolerance",), dict(type=float, default=None, metavar="DEG",
                                 help="angular tolerance in degrees (default 1.5)"))]),
    "validate": (
        "check knowledge YAML files",
        "Check knowledge files against their schemas and against each other. With\n"
        "no PATH, checks the shipped knowledge (plus --kb and APO_KB_PATH); with\n"
        "PATHs, checks them together with the shipped knowledge unless --no-builtin.\n"
        "Every problem is printed as file:line:col: message.",
        ["apo-kb validate", "apo-kb validate my_models/", "apo-kb validate --no-builtin my_knowledge/",
         "apo-kb validate --list-checks"],
        [(("paths",), dict(nargs="*", metavar="PATH", help="knowledge files or folders")),
         (("--list-checks",), dict(action="store_true", help="describe the cross-checks and exit"))]),
    "contacts": (
        "the contacts of the manipulated object in a scene, and their relation",
        "Find the contact pairs between the manipulated object and the environment\n"
        "in a scene file, with their surface classes, mating pair and mechanical\n"
        "properties, and classify them into an assembly relation. With a second\n"
        "scene (--before), the manipulated object is the one that moved.",
        ["apo-kb contacts scenes/curved/bar_across_cradles.yaml",
         "apo-kb contacts scenes/relations/3d-e_peg_through_hole.yaml --json",
         f"apo-kb contacts {_BAR}/s1_bar_across_bodies.yaml --before {_BAR}/s0_parts_waiting.yaml"],
        [(("scene",), dict(metavar="SCENE", help="a scene file")),
         (("--manipulated",), dict(metavar="ID", help="the manipulated object (default: the scene's)")),
         (("--before",), dict(metavar="SCENE", help="the world before the step, to find the moved object"))]),
    "scene": (
        "summarise a scene's objects and their global surfaces",
        "Load a scene file and list its objects: fixed or movable, pose, triangles,\n"
        "and every global surface with its class, equation and mechanical properties.",
        ["apo-kb scene scenes/curved/bolt_in_threaded_hole.yaml",
         "apo-kb scene scenes/relations/3d-a_block_on_table.yaml --json"],
        [(("scene",), dict(metavar="SCENE", help="a scene file"))]),
    "import": (
        "make a scene of an assembly STEP file: one object a part, at its placement",
        "Read an assembly STEP file (through OpenCASCADE: pip install 'apo-kb[step]')\n"
        "and write a scene file with one object for each of its parts: its shape the\n"
        "part from the file (exact planes, cylinders, cones, spheres, tori; faces the\n"
        "file names become surface names), its pose the part's placement. The first\n"
        "part is fixed unless --fixed names others. A STEP file outside the scene's\n"
        "folder is copied into parts/ beside the scene (a scene reads its parts from\n"
        "below its folder only). Add grasps, and move the parts to where they wait.",
        ["apo-kb import scenes/cad/parts/peg_plate_assembly.step --out scenes/cad/peg_plate.yaml",
         "apo-kb import gearbox.step --out gearbox.yaml --fixed housing --fixed shaft"],
        [(("step",), dict(metavar="ASSEMBLY.step", help="the STEP file (AP203, AP214 or AP242)")),
         (("--out",), dict(metavar="SCENE.yaml", required=True, help="the scene file to write")),
         (("--fixed",), dict(action="append", metavar="PART", help="a part that is fixed (repeatable; "
                                                                 "default: the file's first part)")),
         (("--force",), dict(action="store_true", help="replace an existing scene file"))]),
    "recognize": (
        "recognise one step from two world states: task models, slots, program",
        "Compare the world before and after a step: the object that moved, its\n"
        "relations, the task model(s) that achieve the step (a specialised model\n"
        "whose conditions hold, else a tree path chosen by the disassembly test),\n"
        "their instantiated slots and the robot program.",
        [f"apo-kb recognize {_BAR}/s0_parts_waiting.yaml {_BAR}/s1_bar_across_bodies.yaml",
         f"apo-kb recognize {_BAR}/s0_parts_waiting.yaml {_BAR}/s1_bar_across_bodies.yaml --explain",
         "apo-kb recognize BEFORE AFTER --json --program step.txt"],
        [(("before",), dict(metavar="BEFORE", help="scene file of the world before the step")),
         (("after",), dict(metavar="AFTER", help="scene file of the world after the step")),
         (("--manipulated",), dict(metavar="ID", help="the manipulated object (default: the one that moved)")),
         (("--explain",), dict(action="store_true", help="print the chain of decisions that chose the models")),
         (("--program",), dict(metavar="FILE", help="write the program (text; JSON if FILE ends in .json)"))]),
    "propose": (
        "write a task model for a step that no model covers",
        "Propose a task model for the step from BEFORE to AFTER: the observed\n"
        "transition, the surface classes, equal curvature and mates of its\n"
        "contacts as conditions (joined on one contact each), slots from the\n"
        "observables and a macro for the final motion. Writes\n"
        "DIR/task_models/ID.yaml and ID.macro.yaml, checked first, never over\n"
        "a file; then recognise the step with --kb DIR.",
        ["apo-kb propose BEFORE AFTER --out my_kb",
         "apo-kb recognize --kb my_kb BEFORE AFTER",
         "apo-kb propose BEFORE AFTER --out my_kb --id s-to-i-snap --json"],
        [(("before",), dict(metavar="BEFORE", help="scene file of the world before the step")),
         (("after",), dict(metavar="AFTER", help="scene file of the world after the step")),
         (("--out",), dict(metavar="DIR", required=True, help="knowledge folder to write the model into")),
         (("--id",), dict(dest="model_id", metavar="ID", help="the model's id (default: from the transition "
                                                               "and the objects)")),
         (("--manipulated",), dict(metavar="ID", help="the manipulated object (default: the one that moved)"))]),
    "run": (
        "recognise every step of a demonstration and print the whole program",
        "Recognise every step of a demonstration (a demonstration file or a folder of\n"
        "scene files; a recording folder is observed first, see 'apo-kb observe')\n"
        "and print a table of the steps and the program of the whole assembly.\n"
        "With --out DIR, write program.txt, program.json and steps.json; nothing\n"
        "is written unless every step was recognised. The cell's arm (--cell) is\n"
        "checked along every step; a step it cannot do exits 4, naming the command.",
        ["apo-kb run scenes/papers/001_castle/demonstration.yaml",
         "apo-kb run scenes/papers/000_bar --out out/",
         "apo-kb run scenes/papers/000_bar --out out/ --export urscript",
         "apo-kb run scenes/papers/001_castle/demonstration.yaml --cell cells/xarm6.yaml --out out/ --export ros2",
         "apo-kb run scenes/papers/001_castle/demonstration.yaml --report report/",
         "apo-kb run castle_rec                    a recording (apo-kb record)"],
        [(("demonstration",), dict(metavar="DEMONSTRATION",
                                   help="a demonstration file, a folder of scenes, or a recording folder")),
         (("--out",), dict(metavar="DIR", help="write the program and a record of every step here")),
         (("--report",), dict(metavar="DIR", help="write report.html here: a page of every step with pictures")),
         (("--export",), dict(metavar="LANGUAGE", choices=["urscript", "ros2"], help="also write the program "
                              "for a robot to --out (urscript; ros2: trajectory.yaml, behavior_tree.xml)")),
         (("--gripper-driver",), dict(metavar="DRIVER", choices=["log", "robotiq-2f", "digital-io"], help="the "
                                      "URScript's gripper calls: robotiq-2f (URCap), digital-io (tool out 0), log")),
         (("--explain",), dict(action="store_true", help="print the chain of decisions of every step")),
         (("--keep-going",), dict(action="store_true",
                                  help="recognise every step that can be, each from the observed state before "
                                       "it; report the others (exit status 4) and leave them out of the "
                                       "program and --out")),
         (("--cell",), dict(metavar="FILE", help="the robot cell whose arm is checked along every step "
                                                "(default: the shipped Panda, cells/panda.yaml)")),
         (("--no-arm-check",), dict(action="store_true", help="do not check the arm (no joints_deg in "
                                                             "program.json): an arm without a URDF"))]),
    "report": (
        "the HTML page of a saved run",
        "Make the page of 'apo-kb run --report' from the steps.json a run with --out\n"
        "wrote: the demonstration it names is recognised again, with the same knowledge.\n"
        "That demonstration is read only when its path stays in the current folder (no\n"
        "absolute path, no ..); else give it with --demonstration PATH.",
        ["apo-kb run scenes/papers/000_bar --out out/ && apo-kb report out/steps.json --out report/"],
        [(("steps",), dict(metavar="STEPS.json", help="the steps.json of a run")),
         (("--out",), dict(metavar="DIR", required=True, help="where to write report.html")),
         (("--demonstration",), dict(metavar="PATH", help="the demonstration of the run (default: the one "
                                                        "steps.json names, if it is in the current folder)"))]),
    "plot": (
        "draw the Gaussian sphere of normals, the procedure tree or a scene (SVG, PNG)",
        "Draw a picture: 'sphere' the contact normals and their admissible region,\n"
        "'tree' the procedure tree (or the paths between --from and --to), 'scene' a\n"
        "scene with the manipulated object's contacts. The format follows --out's suffix.",
        ["apo-kb plot sphere 1,0,0 -1,0,0 0,0,1 --out sphere.svg",
         "apo-kb plot tree --from 3d-s --to 3d-e --out tree.png",
         "apo-kb plot scene scenes/curved/bar_across_cradles.yaml --out scene.svg"],
        [(("what",), dict(choices=["sphere", "tree", "scene"], help="what to draw")),
         (("inputs",), dict(nargs="*", metavar="INPUT", help="normals X,Y,Z for sphere; a scene file for scene")),
         (("--from",), dict(dest="start", metavar="REL", help="tree: start relation")),
         (("--to",), dict(dest="goal", metavar="REL", help="tree: end relation")),
         (("--out",), dict(metavar="FILE", required=True, help="the picture to write (.svg, .png or .pdf)"))]),
    "completion": (
        "print a shell completion script",
        "Print a completion script for bash or zsh: commands, options and files.\n"
        "Load it from your shell's start-up file.",
        ['eval "$(apo-kb completion bash)"        # in ~/.bashrc',
         'eval "$(apo-kb completion zsh)"         # in ~/.zshrc'],
        [(("shell",), dict(choices=["bash", "zsh"], help="the shell"))]),
    "init": (
        "copy the shipped knowledge into a folder to edit",
        "Copy the shipped knowledge (task_models/ and surface_rules/) into DIR, to\n"
        "edit and then use with --no-builtin --kb DIR. Existing files are never\n"
        "overwritten.",
        ["apo-kb init my_kb", "apo-kb validate --no-builtin my_kb"],
        [(("folder",), dict(metavar="DIR", help="where to copy the knowledge"))]),
    "simulate": (
        "execute a demonstration's program with a Panda in pybullet and recognise the result",
        "Recognise every step of a demonstration, execute the program in pybullet\n"
        "(headless) with the robot of a cell file, and recognise what each executed\n"
        "step produced. A step succeeds when its program ran, the relation and task\n"
        "models recognised again equal the observed ones, and the part rests within\n"
        "1 mm and 1 degree of where it was observed. Exit status 4 when a step fails.",
        ["apo-kb simulate scenes/papers/001_castle/demonstration.yaml",
         "apo-kb simulate scenes/papers/001_castle/demonstration.yaml --json",
         "apo-kb simulate scenes/papers/001_castle/demonstration.yaml --gif castle.gif",
         "apo-kb simulate scenes/papers/001_castle/demonstration.yaml --cell my_cell.yaml --frames frames/"],
        [(("demonstration",), dict(metavar="DEMONSTRATION", help="a demonstration file or a folder of scenes")),
         (("--cell",), dict(metavar="FILE", help="the robot cell (default: the shipped Panda, cells/panda.yaml)")),
         (("--frames",), dict(metavar="DIR", help="write the rendered frames here (frame_0000.png, ...)")),
         (("--gif",), dict(metavar="FILE", help="write the rendered frames as an animated GIF")),
         (("--gui",), dict(action="store_true", help="show pybullet's window (needs a display)"))]),
    "record": (
        "render a demonstration into an RGB-D recording (cameras, frames, truth)",
        "Render a demonstration headless with pybullet's CPU renderer, as a person\n"
        "doing it would be seen by fixed depth cameras: between the states of each\n"
        "step a hand carries the moved object along the step's path; between steps\n"
        "the hand rests. Writes the recording folder of docs/observation.md (BOP\n"
        "camera files, grey and 16-bit depth PNGs, the model library, the first\n"
        "state) and, for evaluation only, the true poses and step frames in truth/.",
        ["apo-kb record scenes/papers/001_castle/demonstration.yaml --out castle_rec",
         "apo-kb record scenes/papers/000_bar/demonstration.yaml --out bar_rec --noise 1 --cameras 3",
         "apo-kb record scenes/papers/001_castle/demonstration.yaml --out rec --fps 15 --seed 7 --size 320x240",
         "apo-kb record scenes/papers/001_castle/demonstration.yaml --out low_rec --cameras 1 --elevation 20"],
        [(("demonstration",), dict(metavar="DEMONSTRATION", help="a demonstration file or a folder of scenes")),
         (("--out",), dict(metavar="REC", required=True, help="the recording folder to write")),
         (("--cameras",), dict(type=int, default=3, metavar="N",
                               help="fixed depth cameras: one over the parts, the others near where they "
                                    "arrive (default 3)")),
         (("--noise",), dict(type=float, default=0.0, metavar="MM",
                             help="standard deviation of the depth noise in mm (default 0)")),
         (("--fps",), dict(type=float, default=10.0, metavar="F", help="frames a second (default 10)")),
         (("--seed",), dict(type=int, default=0, metavar="S", help="seed of the noise (default 0)")),
         (("--size",), dict(default="640x480", metavar="WxH", help="image size in pixels (default 640x480)")),
         (("--elevation",), dict(type=float, metavar="DEG",
                                 help="every camera this many degrees above the parts, 5 to 90 (default: 60 "
                                      "for the one over the parts, 45 for the others)"))]),
    "observe": (
        "observe a recording: the world state after every step, from its frames",
        "Find the steps of a recording by brightness change, the object each step\n"
        "moved by the range difference, its pose by registering its model (ICP),\n"
        "the hand by a superquadric fit, and clean the pose up from the recognised\n"
        "relation. Reads the cameras, frames, model library and first state only,\n"
        "never truth/. Writes DIR/demonstration.yaml, one scene a state and\n"
        "observation.json; 'apo-kb run DIR/demonstration.yaml' then gives the\n"
        "program.",
        ["apo-kb observe castle_rec --out castle_observed",
         "apo-kb observe castle_rec --out castle_observed --json",
         "apo-kb run castle_rec"],
        [(("recording",), dict(metavar="REC", help="a recording folder (holding recording.json)")),
         (("--out",), dict(metavar="DIR", required=True, help="where to write the observed demonstration"))]),
    "locate": (
        "locate a known part in one real depth image: its pose, fit and alternatives",
        "Fit a part's model (a mesh in mm) to one 16-bit depth image, as BOP lays\n"
        "them out: the pose that puts the model's surface where the camera saw it,\n"
        "tried from many orientations and refined by point-to-plane ICP, judged by\n"
        "the points it explains and the free space it would fill. Prints the pose\n"
        "(BOP's cam_R_m2c and cam_t_m2c, in the world too where the camera file\n"
        "gives cam_R_w2c), its fit, the other poses that explain the points and\n"
        "those the part's symmetry makes equal. A box or a mask (a detector's)\n"
        "keeps the points to fit. Exit status 4 when no pose explains enough of them.",
        ["apo-kb locate test/000002/depth/000003.png --camera test/000002/scene_camera.json "
         "--model models/obj_000005.ply --box 376,226,60,91",
         "apo-kb locate depth.png --camera camera.json --model part.ply --mask mask.png --json"],
        [(("depth",), dict(metavar="DEPTH.png", help="a one-channel 16-bit depth PNG")),
         (("--camera",), dict(metavar="FILE", required=True,
                              help="BOP's scene_camera.json (the entry of --image, by default the depth file's "
                                   "name: 000003.png is image 3), one entry of it, or a dataset's camera.json")),
         (("--model",), dict(metavar="MESH", required=True, help="the part's mesh (PLY, STL, OBJ), in mm")),
         (("--box",), dict(metavar="X,Y,W,H", help="fit only the pixels in this box (left, top, width, height)")),
         (("--mask",), dict(metavar="MASK.png", help="fit only the pixels this mask marks (nonzero)")),
         (("--image",), dict(metavar="ID", help="the image's id in scene_camera.json")),
         (("--inlier",), dict(type=float, metavar="MM",
                              help="a point is explained this close to the surface (default: 2.5 mm a metre "
                                   "of depth, at least 1.5 mm)")),
         (("--seed",), dict(type=int, default=0, metavar="S", help="seed of the random starts (default 0)"))]),
    "demo": (
        "the main job on the built-in demonstrations",
        "Show the procedure tree, then recognise the papers' demonstrations (the\n"
        "castle, the block and the stick of 001; the bar, a bolt and a head of 000):\n"
        "for each step the object that moved, its contacts, the task models chosen\n"
        "and why the others were not, and the robot program of the whole assembly.",
        ["apo-kb demo", "apo-kb demo --out out/", "apo-kb demo --json", "apo-kb demo --simulate",
         "apo-kb demo --observe"],
        [(("--out",), dict(metavar="DIR", help="write each demonstration's programs (text, JSON) and steps")),
         (("--observe",), dict(action="store_true",
                               help="also record every demonstration (1 mm depth noise), observe the "
                                    "recording and compare its program with the one from the world models "
                                    "(minutes; exit status 4 when they differ)")),
         (("--simulate",), dict(action="store_true",
                                help="also execute every program in pybullet and recognise the results "
                                     "(minutes; exit status 4 when a step fails)"))]),
    "batch": (
        "run a command over many demonstrations or recordings, on every core or a cluster",
        "Run 'apo-kb COMMAND' (run, observe, record or simulate) on every\n"
        "demonstration file and recording folder under the PATHs (folders, files, or\n"
        "list files of one path a line), on a pool of worker processes (default: one a\n"
        "core) or a Dask cluster (--cluster or APO_KB_CLUSTER; pip install\n"
        "'apo-kb[cluster]'). Writes DIR/results.jsonl and DIR/results.csv, one row an\n"
        "item (status, exit status, relation and models per step, times, peak\n"
        "memory, error), and each item's outputs and result.json to DIR/items/NAME/.\n"
        "Run again, it skips every item whose inputs are unchanged. Options after --\n"
        "go to every item's command. Exit status 4 when an item is not ok.",
        ["apo-kb batch run data/ --out results/",
         "apo-kb batch run data/ --out results/ --workers 2 -- --keep-going",
         "apo-kb batch observe recordings/ --out observed/",
         "apo-kb batch record scenes/papers --out recordings/ -- --noise 1 --cameras 2",
         "apo-kb batch simulate demonstrations.txt --out simulated/ --time-limit 1800",
         "apo-kb batch run data/ --out results/ --cluster tcp://scheduler:8786"],
        [(("batch_command",), dict(choices=["run", "observe", "record", "simulate"], metavar="COMMAND",
                                   help="the command each item gets: run, observe, record or simulate")),
         (("paths",), dict(nargs="+", metavar="PATH",
                           help="a folder to search, a demonstration, a recording, or a list file")),
         (("--out",), dict(metavar="DIR", required=True, help="where the results table and the items' outputs go")),
         (("--workers",), dict(type=int, metavar="N", help="worker processes (default: one a core)")),
         (("--cluster",), dict(metavar="ADDRESS", help="a Dask scheduler, like tcp://host:8786 (default: "
                                                       "APO_KB_CLUSTER; none: this machine)")),
         (("--time-limit",), dict(type=float, default=3600.0, metavar="S",
                                  help="wall seconds an item may take; past it its worker is stopped "
                                       "(default 3600; 0: no limit)")),
         (("--memory-limit",), dict(type=float, default=8192.0, metavar="MB",
                                    help="memory an item may allocate (default 8192; 0: no limit)")),
         (("--retry-failed",), dict(action="store_true",
                                    help="run again the items that timed out, crashed, ran out of memory "
                                         "or met an internal error")),
         (("--list",), dict(action="store_true", help="list the items and whether each would run; run none"))]),
}


#: The outputs of each command, checked before any work: (command, option) ->
#: (kind, suffixes). ``-`` (standard output) is always accepted.
OUTPUTS = {
    ("run", "out"): ("folder", ()), ("run", "report"): ("folder", ()), ("demo", "out"): ("folder", ()),
    ("recognize", "program"): ("file", ()), ("report", "out"): ("folder", ()),
    ("record", "out"): ("folder", ()), ("observe", "out"): ("folder", ()),
    ("simulate", "frames"): ("folder", ()), ("simulate", "gif"): ("file", (".gif",)),
    ("plot", "out"): ("file", (".svg", ".png", ".pdf")), ("import", "out"): ("file", (".yaml", ".yml")),
    ("init", "folder"): ("folder", ()), ("batch", "out"): ("folder", ()),
}


def _common() -> argparse.ArgumentParser:
    common = argparse.ArgumentParser(add_help=False)
    g = common.add_argument_group("knowledge")
    g.add_argument("--kb", metavar="PATH", action="append", default=[],
                   help="a knowledge file or folder to add (repeatable; also APO_KB_PATH)")
    g.add_argument("--no-builtin", action="store_true",
                   help="do not load the shipped knowledge, only --kb and APO_KB_PATH")
    o = common.add_argument_group("output")
    o.add_argument("--json", action="store_true", help="print JSON instead of text")
    o.add_argument("-v", "--verbose", action="count", default=0,
                   help="log what happens (-v info, -vv debug) to stderr")
    o.add_argument("--debug", action="store_true", help="show tracebacks of internal errors")
    return common


class _Parser(argparse.ArgumentParser):
    """argparse with a "did you mean" for mistyped commands and options."""

    def _commands(self) -> dict:
        subs = [a for a in self._actions if isinstance(a, argparse._SubParsersAction)]
        return {c: sp for a in subs for c, sp in a.choices.items()}

    def parse_args(self, args=None, namespace=None):
        # Unknown words are judged against the command that was given, so a
        # suggestion is always an option that command takes.
        ns, extras = self.parse_known_args(args, namespace)
        if extras:
            command = getattr(ns, "command", None)
            self._commands().get(command, self).error(self._unrecognized(extras, command))
        return ns

    def _unrecognized(self, extras, command) -> str:
        message = f"unrecognized arguments: {' '.join(extras)}"
        commands = self._commands()
        own = commands.get(command, self)
        word = extras[0].split("=", 1)[0]
        if not word.startswith("-"):
            return message
        options = [s for a in own._actions for s in a.option_strings]
        close = difflib.get_close_matches(word, options, n=1)
        if close:
            return message + f"; did you mean '{close[0]}'?"
        others = sorted(c for c, sp in commands.items() if c != command
                        and any(word in a.option_strings for a in sp._actions))
        if others and command:
            return message + f"; {word} is an option of {', '.join(others)}, not of {command}"
        return message

    def error(self, message):
        m = re.search(r"invalid choice: '([^']*)'", message)
        commands = list(self._commands())
        if m and commands:
            close = difflib.get_close_matches(m.group(1), commands, n=1)
            if close:
                message += f"; did you mean '{close[0]}'?"
        command = self.prog.partition(" ")[2]
        raise UsageError(f"{command + ': ' if command else ''}{message} (see '{self.prog} --help')")


class UsageError(InputError):
    """A command line argparse cannot take: one line, exit status 2, and a JSON
    error object under --json, as for any other bad input."""


#: Options every command takes, which may also stand before the command.
GLOBAL_FLAGS = {"--json": 0, "-v": 0, "-vv": 0, "--verbose": 0, "--debug": 0, "--no-builtin": 0, "--kb": 1}


def split_batch_options(argv) -> tuple[list, list]:
    """``apo-kb batch run data --out r -- --keep-going``: (the batch's own
    arguments, the options after ``--`` that every item's command gets)."""
    argv = list(argv)
    first = next((a for a in argv if a in COMMANDS), None)
    if first != "batch" or "--" not in argv:
        return argv, []
    k = argv.index("--")
    return argv[:k], argv[k + 1:]


def move_global_options(argv):
    """``apo-kb -v --json transitions`` as ``apo-kb transitions -v --json``: the
    options every command takes are accepted before the command too."""
    argv = list(argv)
    moved, i = [], 0
    while i < len(argv) and argv[i] not in COMMANDS:
        word = argv[i].split("=", 1)[0]
        if word not in GLOBAL_FLAGS:
            return argv
        n = 1 + (GLOBAL_FLAGS[word] if "=" not in argv[i] else 0)
        moved += argv[i:i + n]
        i += n
    if i >= len(argv):
        return argv
    return [argv[i]] + moved + argv[i + 1:]


def build_parser() -> argparse.ArgumentParser:
    """The ``apo-kb`` parser; each subcommand's ``command`` default names it."""
    # No abbreviations: ``--form`` must not become ``--format``, nor a future
    # option's prefix change what an old script means.
    p = _Parser(prog="apo-kb", description=MAIN_HELP, epilog=EPILOG_EXIT, allow_abbrev=False,
                formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("-V", "--version", action="version", version=f"apo-kb {__version__}")
    sub = p.add_subparsers(dest="command", metavar="COMMAND", parser_class=_Parser)
    common = _common()
    for name, (help_, description, examples, arguments) in COMMANDS.items():
        epilog = "examples:\n" + "\n".join(f"  {e}" for e in examples) + "\n\n" + EPILOG_EXIT
        sp = sub.add_parser(name, parents=[common], help=help_, description=description, epilog=epilog,
                            allow_abbrev=False, formatter_class=argparse.RawDescriptionHelpFormatter)
        for flags, kwargs in arguments:
            sp.add_argument(*flags, **kwargs)
    return p


_VECTOR = re.compile(r"^[-+]?[\d.]")


def protect_vectors(argv):
    """Move X,Y,Z arguments that start with '-' behind '--' so argparse takes them
    as values, not options (``apo-kb classify -1,0,0``, ``apo-kb plot sphere -1,0,0``)."""
    argv = list(argv)
    cmd = "classify" if "classify" in argv else ("sphere" if "plot" in argv and "sphere" in argv else None)
    if cmd is None or "--" in argv:
        return argv
    i = argv.index(cmd)
    vectors = [a for a in argv[i + 1:] if a.startswith("-") and "," in a and _VECTOR.match(a[1:])]
    if not vectors:
        return argv
    rest = [a for a in argv[i + 1:] if a not in vectors]
    others = [a for a in rest if not ("," in a and _VECTOR.match(a.lstrip("-+")))]
    plain = [a for a in argv[i + 1:] if a not in others]
    if cmd == "sphere":  # the word before the vectors is itself a positional: keep them together
        return argv[:i] + others + ["sphere", "--"] + plain
    return argv[:i + 1] + others + ["--"] + plain
