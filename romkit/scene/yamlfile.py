"""Reading a scene file's YAML safely: size and nesting limits, no duplicate keys.

`read_scene_data` reads a scene file with `SceneLoader` (a ``yaml.SafeLoader``: no
Python tags) after checking its size; the loader counts the nesting depth as it
composes (so the recursive composer can never exhaust Python's stack) and refuses an
alias inside the value it names; a key given twice in one mapping is a problem at its
key path.
`romkit.scene.model` turns the problems into a `SceneError`.
"""

from __future__ import annotations

import os
import stat
from pathlib import Path

import yaml

__all__ = ["MAX_SCENE_BYTES", "MAX_SCENE_DEPTH", "SceneLoader", "read_scene_data"]

#: Largest scene file, bytes.
MAX_SCENE_BYTES = 1 << 20
#: Deepest nesting of mappings and lists (a scene needs 4).
MAX_SCENE_DEPTH = 32


class _Limit(Exception):
    """A scene beyond the loader's limits, at an event's line."""

    def __init__(self, message: str, event: yaml.Event) -> None:
        assert event.start_mark is not None  # the parser marks every event
        super().__init__(f"line {event.start_mark.line + 1}: {message}")


class SceneLoader(yaml.SafeLoader):
    """``yaml.SafeLoader`` that refuses deep nesting, recursive aliases and repeated keys.

    Nesting is counted while composing, before the (recursive) composer goes deeper,
    so Python's stack is never at risk.

    Parameters
    ----------
    stream : str
        The YAML text.
    """

    def __init__(self, stream: str) -> None:
        super().__init__(stream)
        self._open_anchors: list[str | None] = []

    def compose_node(self, parent: yaml.Node | None, index: object) -> yaml.Node | None:
        """`yaml.composer.Composer.compose_node`, refusing deep nesting and recursive aliases.

        Parameters
        ----------
        parent : yaml.Node or None
            The collection node that contains this one; None for the document's root.
        index : object
            Where the node sits in `parent`: an index, None (a key) or the key's node.

        Returns
        -------
        yaml.Node or None
        """
        event = self.peek_event()
        if isinstance(event, yaml.AliasEvent) and event.anchor in self._open_anchors:
            raise _Limit(f"alias *{event.anchor} refers to a value that contains it", event)
        if not isinstance(event, (yaml.MappingStartEvent, yaml.SequenceStartEvent)):
            # stub says int; PyYAML also passes None (a key) or the key's Node (a value)
            return super().compose_node(parent, index)  # type: ignore[arg-type]
        if len(self._open_anchors) >= MAX_SCENE_DEPTH:
            raise _Limit(f"nested deeper than {MAX_SCENE_DEPTH} levels", event)
        self._open_anchors.append(event.anchor)
        try:
            # stub says int; PyYAML also passes None (a key) or the key's Node (a value)
            return super().compose_node(parent, index)  # type: ignore[arg-type]
        finally:
            self._open_anchors.pop()

    def construct_mapping(self, node: yaml.MappingNode, deep: bool = False) -> dict:
        """`yaml.constructor.SafeConstructor.construct_mapping`, refusing repeated keys.

        Parameters
        ----------
        node : yaml.MappingNode
        deep : bool
            Construct the values' contents at once.

        Returns
        -------
        dict

        Raises
        ------
        yaml.constructor.ConstructorError
            If a key appears twice (naming the line of its first appearance).
        """
        if isinstance(node, yaml.MappingNode):
            seen: dict[object, int] = {}
            for key_node, _ in node.value:
                if key_node.tag == "tag:yaml.org,2002:merge":
                    continue
                key = self.construct_object(key_node, deep=True)
                try:
                    repeated = key in seen
                except TypeError:
                    continue  # unhashable: the base class reports it
                if repeated:
                    raise yaml.constructor.ConstructorError(
                        "while constructing a mapping",
                        node.start_mark,
                        f"found duplicate key {key!r} (first on line {seen[key] + 1})",
                        key_node.start_mark,
                    )
                seen[key] = key_node.start_mark.line
        return super().construct_mapping(node, deep=deep)


def _key_text(node: yaml.Node) -> str:
    return str(node.value) if isinstance(node, yaml.ScalarNode) else "?"


def _duplicate_keys(root: yaml.Node | None) -> list[tuple[str, str]]:
    """``(key path, problem)`` of each key repeated in a mapping, walking without recursion."""
    problems: list[tuple[str, str]] = []
    stack: list[tuple[yaml.Node, str]] = [(root, "")] if root is not None else []
    visited: set[int] = set()
    while stack:
        node, path = stack.pop()
        if id(node) in visited:
            continue
        visited.add(id(node))
        if isinstance(node, yaml.SequenceNode):
            stack.extend((v, f"{path}[{i}]") for i, v in enumerate(node.value))
        elif isinstance(node, yaml.MappingNode):
            first: dict[tuple[str, str], int] = {}
            for k, v in node.value:
                name = _key_text(k)
                child = f"{path}.{name}" if path else name
                ident = (k.tag, name)
                if isinstance(k, yaml.ScalarNode) and k.tag != "tag:yaml.org,2002:merge":
                    if ident in first:
                        problems.append(
                            (
                                child,
                                f"key given twice (lines {first[ident] + 1} and "
                                f"{k.start_mark.line + 1}); keep one",
                            )
                        )
                    first.setdefault(ident, k.start_mark.line)
                stack.append((v, child))
    return problems


def read_scene_data(path: Path) -> tuple[object, list[tuple[str, str]]]:
    """The data of a scene file and the problems that prevent reading it.

    Parameters
    ----------
    path : Path

    Returns
    -------
    data : object
        As ``yaml.safe_load`` gives (None when there are problems).
    problems : list of (str, str)
        ``(key path, problem)``; the key path is ``""`` for the file as a whole.

    Raises
    ------
    FileNotFoundError
        If the file does not exist.
    """
    st = os.stat(path)
    if not stat.S_ISREG(st.st_mode):
        return None, [("", "expected a regular file")]
    if st.st_size > MAX_SCENE_BYTES:
        return None, [("", f"{st.st_size} bytes; a scene file may have {MAX_SCENE_BYTES}")]
    with open(path, "rb") as fh:
        raw = fh.read(MAX_SCENE_BYTES + 1)
    try:
        text = raw.decode("utf-8")
    except UnicodeDecodeError as exc:
        line = raw[: exc.start].count(b"\n") + 1
        return None, [("", f"line {line}: expected UTF-8 text, got undecodable bytes")]
    try:
        loader = SceneLoader(text)
        try:
            node = loader.get_single_node()
            problems = _duplicate_keys(node)
            if problems:
                return None, problems
            data = None if node is None else loader.construct_document(node)
        finally:
            loader.dispose()
    except _Limit as exc:
        return None, [("", str(exc))]
    except yaml.YAMLError as exc:
        mark = getattr(exc, "problem_mark", None)
        where = f"line {mark.line + 1}: " if mark is not None else ""
        what = " ".join(str(exc).split())
        return None, [("", f"{where}not valid YAML (safe subset): {what}")]
    return data, []
