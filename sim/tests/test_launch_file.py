"""launch_scripts/srgnav.launch.py, checked without ROS's `launch` package (not on PyPI): it
compiles, defines generate_launch_description, and declares exactly the documented arguments,
each with a description. Starts no process."""
import ast
import pathlib

LAUNCH_FILE = pathlib.Path(__file__).resolve().parents[2] / "launch_scripts" / "srgnav.launch.py"

ARGUMENTS = {
    "node_executable", "params_file", "namespace", "node_name", "model_path",
    "detections", "pose", "target", "map", "navigate_to_pose", "find_object",
}


def tree():
    source = LAUNCH_FILE.read_text()
    compile(source, str(LAUNCH_FILE), "exec")
    return ast.parse(source, filename=str(LAUNCH_FILE))


def declarations():
    """(name, description) of every DeclareLaunchArgument(...) call, as written."""
    found = []
    for node in ast.walk(tree()):
        if not isinstance(node, ast.Call):
            continue
        func = node.func
        called = func.id if isinstance(func, ast.Name) else func.attr if isinstance(func, ast.Attribute) else None
        if called != "DeclareLaunchArgument":
            continue
        keywords = {k.arg: k.value for k in node.keywords}
        name = node.args[0] if node.args else keywords.get("name")
        assert isinstance(name, ast.Constant) and isinstance(name.value, str), \
            f"line {node.lineno}: the argument's name must be a string literal"
        description = keywords.get("description")
        found.append((name.value, description.value if isinstance(description, ast.Constant) else description))
    return found


def test_defines_generate_launch_description():
    functions = {n.name for n in tree().body if isinstance(n, ast.FunctionDef)}
    assert "generate_launch_description" in functions


def test_declares_exactly_the_documented_arguments():
    names = [name for name, _ in declarations()]
    assert len(names) == len(set(names)), f"declared more than once: {sorted(n for n in set(names) if names.count(n) > 1)}"
    assert set(names) == ARGUMENTS


def test_every_argument_has_a_description():
    for name, description in declarations():
        assert isinstance(description, str) and description.strip(), f"{name} has no description"
