"""One studio session: the design being built, its pose, its behaviors, and their verdicts.

Everything a browser tab does goes through a :class:`Session`, so it can be tested without a
browser: building, posing, behaviors, their checks, the pictures the page shows and the MuJoCo
simulation it plays back, which standard-library designs the design contains, whose behaviors
(carried through each embedding) it can adopt as its own, and a fix of a failing verdict searched for in
the background (:meth:`Session.suggest_fix`). A session reads designs from the standard
library, the built-in module types (a single module of the type, named as design files name it:
``ckbot``) and its workspace folder, and writes only into the workspace; a path that leads anywhere
else (the file named, or a part file it names) is refused. Faces join only as their connectors
allow (:meth:`Session.joinable_faces`, :meth:`Session.join_offsets`). A change that fails (a face
already used, connectors that do not join, a file that does not load, a behavior with a syntax
error) raises a :class:`~modcad.errors.ModcadError` and leaves the session as it was.
"""

from __future__ import annotations

import math
import re
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import NDArray

from modcad import naming
from modcad.behavior import language
from modcad.behavior.schedule import Run, execute
from modcad.configuration.configuration import Configuration, compose
from modcad.configuration.design_file import parse_design
from modcad.embedding import Contained, adoptions, contents_text, library_contents
from modcad.errors import ModcadError, OffsetError, choices
from modcad.explore.variants import vary
from modcad.library import LIBRARY_DIR, library_names, library_path
from modcad.loading import is_path_like, load, save
from modcad.modules import Connector
from modcad.studio.catalog import is_module_type, module_type_file, module_type_label, module_type_text, module_types
from modcad.studio.pictures import Picture, design_preview, timeline_with_axis
from modcad.studio.playback import Simulated, simulate_for_playback
from modcad.studio.suggestion import FixSearch, Suggestion
from modcad.verify import verify, verify_state
from modcad.verify.report import Report
from modcad.verify.rest import Resting
from modcad.verify.stability import Support

if TYPE_CHECKING:
    from modcad.render.timeline import TimeAxis

Array = NDArray[np.float64]
NAME = re.compile(r"^[A-Za-z_][A-Za-z0-9_]*$")
KEPT_CONTENTS = 16  # structures whose library contents a session remembers (undo and redo go back to them)


def size_text(modules: int, order: int) -> str:
    """A design's size as the studio states it everywhere: ``1 module, order 0``, ``9 modules, order 2``."""
    return f"{_count(modules, 'module')}, order {order}"


def _headline(config: Configuration) -> str:
    """A loaded design's name and size, ``module: 1 module, order 0``."""
    return f"{config.name}: {size_text(config.module_count, config.order)}"


def _count(number: int, noun: str) -> str:
    return f"{number} {noun}" if number == 1 else f"{number} {noun}s"


_PREVIEWS: dict[tuple[Path, int], Picture] = {}  # by file and modification time; shared, as pictures are read-only


@dataclass(frozen=True)
class Draft:
    """What a design is made of, as the studio edits it (every change makes a new draft)."""

    name: str
    parts: tuple[tuple[str, Configuration], ...]
    connections: tuple[tuple[str, str, float], ...] = ()
    state: tuple[tuple[str, float], ...] = ()
    behaviors: tuple[tuple[str, str], ...] = ()
    root: str | None = None
    description: str = ""
    rest: str | None = None  # the face down on the ground (None: the root upright, or the first part's rest)
    offsets: tuple[tuple[str, float], ...] = ()  # connections inside parts joined at another turn
    rejoins: tuple[tuple[str, str], ...] = ()  # connections inside parts joined at another face (old -> new)
    # A single module opened as it is: the studio holds it as part m1 (so its joints read m1.tilt and
    # it can be renamed), but it is the module, of order 0, until something is attached to it.
    lone_module: bool = False

    @classmethod
    def of(cls, config: Configuration) -> Draft:
        if config.is_module:
            return cls(name=config.name, parts=(("m1", config),), lone_module=True)
        return cls(
            name=config.name,
            parts=tuple(config.parts),
            connections=tuple((c.face_a, c.face_b, c.offset_deg) for c in config.own_connections),
            state=tuple(config.own_state.items()),
            behaviors=tuple(config.behaviors.items()),
            root=config.root_module,
            description=config.description,
            rest=config.rest_face,
            offsets=tuple(config.own_offsets.items()),
            rejoins=tuple(config.own_rejoins.items()),
        )

    @property
    def structure(self) -> tuple[object, ...]:
        """What the library designs it contains depend on: its parts (by identity, as loading shares them),
        their names and how they are joined; not its pose, state or behaviors."""
        return (tuple((name, id(part)) for name, part in self.parts), self.connections, self.offsets, self.rejoins)

    def build(self) -> Configuration:
        return compose(
            dict(self.parts),
            list(self.connections),
            name=self.name,
            description=self.description,
            root=self.root,
            state=dict(self.state),
            behaviors=dict(self.behaviors),
            rest=self.rest,
            offsets=dict(self.offsets),
            rejoins=dict(self.rejoins),
        )


@dataclass(frozen=True)
class Verdict:
    """The checks of the design in its current pose, with what the 3D view draws."""

    report: Report
    support: Support  # where the design rests (after rolling on its wheels, if it does)
    colliding: frozenset[str]  # modules to paint red
    resting: Resting

    @property
    def stable(self) -> bool:
        """The design stands where it comes to rest (as the stability finding says)."""
        return not any(f.check == "stability" and f.severity == "error" for f in self.report.findings)

    @property
    def rolled_deg(self) -> float:
        return math.degrees(float(self.resting.rolled[0]))


@dataclass
class Session:
    workspace: Path
    start: str = "module"  # the design the session opens on
    draft: Draft = field(init=False)
    design: Configuration = field(init=False)
    pose: Array = field(init=False)
    undo_stack: list[tuple[Draft, Array]] = field(default_factory=list)
    redo_stack: list[tuple[Draft, Array]] = field(default_factory=list)
    # by structure: the draft it was found for (keeping its parts, so their ids stay theirs), the library
    # designs found, and every behavior adoptable through them
    _found: dict[tuple[object, ...], tuple[Draft, tuple[Contained, ...], dict[str, str]]] = field(
        default_factory=dict, init=False, repr=False
    )
    _fix: FixSearch | None = field(default=None, init=False, repr=False)  # the last *Suggest a fix* search

    def __post_init__(self) -> None:
        self.workspace = Path(self.workspace).resolve()
        self.workspace.mkdir(parents=True, exist_ok=True)
        self._set(Draft.of(self.load_design(self.start)), None)

    # --- designs in the library and the workspace -------------------------
    def designs(self) -> list[str]:
        """Library names, then module types, then workspace files (``workspace/NAME.yaml`` as ``NAME.yaml``)."""
        files = sorted(p.name for p in self.workspace.glob("*.yaml") if p.is_file())
        return [*library_names(), *module_types(), *files]

    def label(self, name: str) -> str:
        """How the library list shows a design: its name, or for a module type what it is
        (``module type: ckbot — CKBot-style hinge module…``)."""
        return module_type_label(name) if is_module_type(name) else name

    def path_of(self, name: str) -> Path:
        """The file of a design name, which must be in the library or the workspace (a module type's: its data file)."""
        if name in library_names():
            return library_path(name)
        if is_module_type(name):
            path = module_type_file(name)
            if path is not None:
                return path
        if not name.endswith(".yaml") and "/" not in name and "\\" not in name:
            raise ModcadError(
                f"unknown design '{name}': designs are the library's ({', '.join(library_names())}), the module "
                f"types ({', '.join(module_types())}) and the workspace's .yaml files"
            )
        candidate = (self.workspace / name).resolve()
        if candidate.parent != self.workspace or candidate.suffix != ".yaml":
            raise ModcadError(
                f"'{name}' is outside the library and the workspace; the studio opens library designs "
                f"and .yaml files in {self.workspace}"
            )
        if not candidate.is_file():
            raise ModcadError(f"no design '{name}'; designs are the library's and the workspace's: {', '.join(self.designs())}")
        return candidate

    def load_design(self, name: str) -> Configuration:
        """A design of the library or the workspace, or a single module of a module type; a workspace
        file with a part outside the library and the workspace is refused unread."""
        if is_module_type(name):
            return load(name)
        path = self.path_of(name)
        if path.parent == self.workspace:  # library designs name library designs
            self._check_parts(name, path, {path})
        return load(path)

    def _check_parts(self, name: str, path: Path, seen: set[Path]) -> None:
        """Refuse ``path`` (the file of design ``name``) if a part it names, or theirs, is a file outside the
        library and the workspace. Parts are resolved as loading resolves them: a library name, or a path
        relative to the file that names it; only files inside the workspace are read to follow them."""
        try:
            spec, _ = parse_design(path.read_text(encoding="utf-8"), str(path))
        except (ModcadError, OSError, UnicodeDecodeError):
            return  # a file that does not load: loading reports it, in its own words
        for instance, reference in spec.parts.items():
            if not is_path_like(reference):
                continue  # a library name
            target = (path.parent / reference).resolve()
            if target.is_relative_to(LIBRARY_DIR.resolve()):
                continue
            if not target.is_relative_to(self.workspace):
                where = "" if path == self.path_of(name) else f" (in {path.relative_to(self.workspace)})"
                raise ModcadError(
                    f"'{name}': part '{instance}'{where} is '{reference}', which leads outside the library and the "
                    f"workspace; the studio reads only library designs and files in {self.workspace}"
                )
            if target.is_file() and target not in seen:  # a missing file or a cycle: loading reports it
                seen.add(target)
                self._check_parts(name, target, seen)

    def describe(self, name: str) -> str:
        """A line about a design for the library panel (for a module type: what it is and what its faces join)."""
        config = self.load_design(name)
        if is_module_type(name):
            return module_type_text(name, size_text(config.module_count, config.order))
        return f"{_headline(config)}, {_count(len(config.behaviors), 'behavior')}"

    def preview_image(self, name: str) -> Picture:
        """A small picture of a library or workspace design (kept while its file is unchanged)."""
        config = self.load_design(name)  # refuses what the studio does not read, even if pictured before
        path = self.path_of(name)
        key = (path, path.stat().st_mtime_ns)
        if key not in _PREVIEWS:
            _PREVIEWS[key] = design_preview(config, title=_headline(config))
        return _PREVIEWS[key]

    @property
    def order(self) -> int:
        """The order of the design being built: 0 for a lone module, else its composition's."""
        return 0 if self.draft.lone_module else self.design.order

    def size_text(self) -> str:
        """The size of the design being built, ``1 module, order 0``."""
        return size_text(self.design.module_count, self.order)

    # --- building -----------------------------------------------------------
    def open(self, name: str) -> None:
        config = self.load_design(name)
        self._change(Draft.of(config), None)

    def free_faces(self, name: str | None = None) -> list[str]:
        """Faces not yet joined, of the current design (or of another design by name)."""
        config = self.design if name is None else self.load_design(name)
        used = {f for c in config.connections for f in (c.face_a, c.face_b)}
        return [f for f in config.faces if f not in used]

    def joinable_faces(self, face: str | None, other: str) -> list[str]:
        """The free faces of design ``other`` whose connectors join ``face`` of the current design at some
        offset (every free face when ``face`` is None)."""
        return [f for f, why in self.part_face_reasons(face, other).items() if why is None]

    def join_offsets(self, face: str, other: str, other_face: str) -> tuple[int, ...]:
        """The offsets (degrees) at which ``other_face`` of design ``other`` can join ``face``; a
        :class:`~modcad.errors.ConnectorError` naming both faces (as the attached part's would be named)
        and what each connector joins when they cannot."""
        return self._attachment(face, other, other_face)[3]

    def _face_connector(self, face: str) -> Connector:
        if face not in self.design.faces:
            raise ModcadError(f"the current design has no face '{face}'; click a face marker or choose one from the list")
        return self.design.connector_of(face)

    def _attachment(self, face: str, other: str, other_face: str) -> tuple[str, Configuration, str, tuple[int, ...]]:
        """What attaching ``other`` at ``other_face`` to ``face`` would add: the part's instance name, the
        part, its face in the design, and the offsets the two connectors allow (or a ConnectorError)."""
        self._face_connector(face)
        part = self.load_design(other)
        if other_face not in part.faces:
            raise ModcadError(f"'{other}' has no face '{other_face}'; its free faces are {', '.join(self.free_faces(other))}")
        base = re.sub(r"\W", "_", Path(other).stem) or "part"
        taken = {name for name, _ in self.draft.parts}
        instance = next(f"{base}{n}" for n in range(1, 10_000) if f"{base}{n}" not in taken)
        # A single module's faces are named after it (module.left); inside a composition, after the part.
        new_face = f"{instance}.{other_face.rpartition('.')[2] if part.is_module else other_face}"
        # The parts side by side, unjoined and unchecked (as composing starts), only to ask the connectors:
        # the error then names the faces as composing would.
        side_by_side = Configuration(name=self.design.name, parts=(*self.draft.parts, (instance, part)))
        return instance, part, new_face, side_by_side.join_offsets(face, new_face)

    def attach(self, face: str, other: str, other_face: str, offset: float) -> str:
        """Join a design from the library or workspace (or a module of a module type) at ``other_face`` to
        ``face``, at an offset their connectors allow; the new part's name."""
        draft, instance = self._attached_draft(face, other, other_face, offset)
        self._change(draft, self._pose_by_name())
        return instance

    def attached(self, face: str, other: str, other_face: str, offset: float) -> tuple[Configuration, str]:
        """What :meth:`attach` would make, changing nothing: the design with the part, and the part's name
        (a ghost of it is shown before *Attach*)."""
        draft, instance = self._attached_draft(face, other, other_face, offset)
        return draft.build(), instance

    def _attached_draft(self, face: str, other: str, other_face: str, offset: float) -> tuple[Draft, str]:
        instance, part, new_face, allowed = self._attachment(face, other, other_face)
        if offset not in allowed:
            raise OffsetError(
                f"offset {offset:g}° is not one of {', '.join(map(str, allowed))}, the offsets at which "
                f"'{face}' and '{new_face}' join"
            )
        draft = replace(
            self.draft,
            parts=(*self.draft.parts, (instance, part)),
            connections=(*self.draft.connections, (face, new_face, float(offset))),
            rest=None if face == self.draft.rest else self.draft.rest,  # built onto: it no longer lies on that face
            lone_module=False,
        )
        return draft, instance

    def part_face_reasons(self, face: str | None, other: str) -> dict[str, str | None]:
        """Every free face of design ``other``, with None where it can join ``face`` of the current design
        (every one when ``face`` is None) or why it cannot."""
        free = self.free_faces(other)
        if face is None:
            return dict.fromkeys(free)
        part = self.load_design(other)
        mine = self._face_connector(face)
        out: dict[str, str | None] = {}
        for f in free:
            theirs = part.connector_of(f)
            if not mine.joins(theirs):
                out[f] = (
                    f"{f} has a {theirs.name} connector, which does not join {face}'s {mine.name} "
                    f"({mine.name} joins {', '.join(mine.mates) or 'nothing'})"
                )
            elif not mine.offsets_with(theirs):
                out[f] = f"{f} and {face} share no offset at which they join"
            else:
                out[f] = None
        return out

    def state_for(self, design: Configuration) -> Array:
        """A state of ``design`` (another design with this one's joints, e.g. this one with a part attached):
        its default state, with this pose at every joint the two share."""
        state = np.array(design.default_state, dtype=float)
        for joint, angle in self._pose_by_name().items():
            if joint in design.joint_index:
                state[design.joint_index[joint]] = angle
        return state

    def part_of(self, module: str) -> str:
        """The part (of the design being built) that module ``module`` belongs to."""
        if self.draft.lone_module:
            return "m1"
        return naming.top(module)

    def remove_part(self, name: str) -> list[str]:
        """Remove part ``name`` with its connections, and with the behaviors, state, offsets and rejoins
        that name it (a behavior that uses a removed behavior goes too); the behaviors removed. Refused
        when it is the only part, or when the parts left would not hold together."""
        names = [n for n, _ in self.draft.parts]
        if name not in names:
            raise ModcadError(f"no part '{name}'; parts are {', '.join(names)}")
        if len(names) == 1:
            raise ModcadError(f"'{name}' is the design's only part; open another design instead of removing it")

        def inside(path: str) -> bool:
            return naming.is_within(path, name)

        removed: set[str] = set()
        while True:  # a behavior that uses the part, or a behavior removed, goes
            more = {
                b
                for b, text in self.draft.behaviors
                if b not in removed and any(inside(n) or n in removed for n in language.names_used(text))
            }
            if not more:
                break
            removed |= more
        connections = tuple(c for c in self.draft.connections if not (inside(c[0]) or inside(c[1])))
        draft = replace(
            self.draft,
            parts=tuple((n, c) for n, c in self.draft.parts if n != name),
            connections=connections,
            state=tuple((j, v) for j, v in self.draft.state if not inside(j)),
            behaviors=tuple((b, t) for b, t in self.draft.behaviors if b not in removed),
            root=None if self.draft.root and inside(self.draft.root) else self.draft.root,
            rest=None if self.draft.rest and inside(self.draft.rest) else self.draft.rest,
            offsets=tuple((f, o) for f, o in self.draft.offsets if not inside(f)),
            rejoins=tuple((a, b) for a, b in self.draft.rejoins if not inside(a)),
        )
        pose = {j: v for j, v in self._pose_by_name().items() if not inside(j)}
        try:
            self._change(draft, pose)
        except ModcadError as error:
            raise ModcadError(f"removing part '{name}' leaves a design that cannot be built: {error}") from None
        return sorted(removed)

    def rename_part(self, old: str, new: str) -> None:
        names = [name for name, _ in self.draft.parts]
        if old not in names:
            raise ModcadError(f"no part '{old}'; parts are {', '.join(names)}")
        if not NAME.match(new):
            raise ModcadError(f"part name '{new}' is not a name: use letters, digits and '_', not starting with a digit")
        if new in names:
            raise ModcadError(f"a part is already named '{new}'")

        def moved(path: str) -> str:
            return naming.replace_prefix(path, old, new)

        draft = replace(
            self.draft,
            parts=tuple((new if name == old else name, config) for name, config in self.draft.parts),
            connections=tuple((moved(a), moved(b), o) for a, b, o in self.draft.connections),
            state=tuple((moved(j), v) for j, v in self.draft.state),
            behaviors=tuple((n, language.rename_part(text, old, new)) for n, text in self.draft.behaviors),
            root=moved(self.draft.root) if self.draft.root else None,
            rest=moved(self.draft.rest) if self.draft.rest else None,
            offsets=tuple((moved(f), o) for f, o in self.draft.offsets),
            rejoins=tuple((moved(old_face), moved(new_face)) for old_face, new_face in self.draft.rejoins),
        )
        pose = {moved(j): v for j, v in self._pose_by_name().items()}
        self._change(draft, pose)

    def set_joint(self, joint: str, angle: float) -> None:
        """Pose one joint (radians); no undo step, as a slider moves continuously."""
        if joint not in self.design.joint_index:
            raise ModcadError(f"no joint '{joint}'")
        j = self.design.joint_index[joint]
        lower, upper = self.design.tables.joint_limits[j]
        self.pose = self.pose.copy()
        self.pose[j] = float(np.clip(angle, lower, upper))
        self._outdate_fix()

    def undo(self) -> bool:
        return self._step(self.undo_stack, self.redo_stack)

    def redo(self) -> bool:
        return self._step(self.redo_stack, self.undo_stack)

    def _step(self, back: list[tuple[Draft, Array]], forth: list[tuple[Draft, Array]]) -> bool:
        if not back:
            return False
        forth.append((self.draft, self.pose))
        draft, pose = back.pop()
        self._set(draft, None)
        self.pose = pose
        return True

    def _pose_by_name(self) -> dict[str, float]:
        return dict(zip(self.design.joints, map(float, self.pose), strict=True))

    def _change(self, draft: Draft, pose: dict[str, float] | None) -> None:
        previous = (self.draft, self.pose)
        self._set(draft, pose)  # raises, and changes nothing, when the draft does not compose
        self.undo_stack.append(previous)
        self.redo_stack.clear()

    def _set(self, draft: Draft, pose: dict[str, float] | None) -> None:
        design = draft.build()
        state = np.array(design.default_state, dtype=float)
        for joint, angle in (pose or {}).items():
            if joint in design.joint_index:
                state[design.joint_index[joint]] = angle
        self.draft, self.design, self.pose = draft, design, state
        self._outdate_fix()

    def _posed_draft(self) -> Draft:
        """The draft with the pose as its own state (the joints posed away from the design's default state)."""
        default = self.design.default_state
        posed = {j: v for j, v in self._pose_by_name().items() if abs(v - default[self.design.joint_index[j]]) > 1e-12}
        return replace(self.draft, state=(*((j, v) for j, v in self.draft.state if j not in posed), *posed.items()))

    # --- verdicts ---------------------------------------------------------------
    def verdict(self, state: Array | None = None) -> Verdict:
        """Stability, collisions, loads and limits of the design posed at ``state`` (default: the pose)."""
        state = self.pose if state is None else state
        report, resting = verify_state(self.design, np.asarray(state, dtype=float))
        colliding = frozenset(m for f in report.by_check("collision") for m in f.modules)
        return Verdict(report, resting.support, colliding, resting)

    # --- suggesting a fix ----------------------------------------------------------------
    def suggest_fix(self, behavior: str | None = None) -> Suggestion:
        """Start searching, in the background, for the fewest changes (connection offsets, starting angles,
        faces a part joins at) that make the design in its pose verify valid, with ``behavior`` when given;
        where it stands (:meth:`suggestion` tells later). A search already running is dropped; the next
        change of the design outdates this one."""
        if behavior is not None:
            self.design.behavior(behavior)  # an unknown behavior is refused before the search starts
        self._outdate_fix()
        self._fix = FixSearch(self._posed_draft().build(), behavior)
        return self._fix.suggestion()

    def suggestion(self) -> Suggestion | None:
        """Where the last search for a fix stands (None when none was asked since the last one applied)."""
        return None if self._fix is None else self._fix.suggestion()

    def apply_suggestion(self) -> list[str]:
        """Make the suggested fix's changes, as one undo step; the change lines. A ModcadError, and no
        change, when there is no fix to apply (none asked, still searching, none found, or the design has
        changed since it was asked)."""
        if self._fix is None:
            raise ModcadError("there is no suggested fix to apply; ask for one first (Suggest a fix)")
        search = self._fix
        changes = search.changes()
        fixed = vary(search.design, changes)  # the design as asked (posed) with the changes, as its file states them
        draft = replace(
            self.draft,  # as it was asked (saving since may have renamed it)
            connections=tuple((c.face_a, c.face_b, c.offset_deg) for c in fixed.own_connections),
            state=tuple(fixed.own_state.items()),
            offsets=tuple(fixed.own_offsets.items()),
            rejoins=tuple(fixed.own_rejoins.items()),
        )
        self._change(draft, None)  # the pose: the fixed design's state, which holds the pose it was asked in
        self._fix = None
        return [c.text() for c in changes]

    def drop_suggestion(self) -> None:
        """Stop the search for a fix, if one runs, and forget its answer."""
        self._outdate_fix()
        self._fix = None

    def _outdate_fix(self) -> None:
        if self._fix is not None:
            self._fix.outdate()

    # --- behaviors -----------------------------------------------------------------
    def behaviors(self) -> list[str]:
        """Own behaviors, then the parts' under their instance paths."""
        catalog = self.design.behavior_catalog
        return [*catalog.own, *catalog.inherited]

    def add_behavior(self, name: str, text: str) -> None:
        """Add (or replace) an own behavior; a syntax or name error leaves the design as it was."""
        self._add_behaviors({name: text})

    def _add_behaviors(self, new: dict[str, str]) -> None:
        """Add (or replace) own behaviors in one undo step; an error in any leaves the design as it was."""
        for name in new:
            if not NAME.match(name):
                raise ModcadError(f"behavior name '{name}' is not a name: use letters, digits and '_'")
        behaviors = dict(self.draft.behaviors)
        behaviors.update({name: text.strip() for name, text in new.items()})
        draft = replace(self.draft, behaviors=tuple(behaviors.items()))
        candidate = draft.build()
        for name in new:
            candidate.behavior(name)  # parses and resolves: raises BehaviorError with line and column
        self._change(draft, self._pose_by_name())

    def compose_behaviors(self, name: str, how: str, members: list[str]) -> str:
        if how not in ("series", "parallel"):
            raise ModcadError(f"compose with 'series' or 'parallel', not '{how}'")
        if len(members) < 2:
            raise ModcadError("choose at least two behaviors to compose")
        text = f"{how}({', '.join(members)})"
        self.add_behavior(name, text)
        return text

    # --- library designs it contains, and their behaviors ------------------------------
    def contents(self) -> tuple[Contained, ...]:
        """The standard-library designs the design contains, largest first, each with its embeddings
        (found once per structure: a pose or a behavior does not change them)."""
        return self._library()[0]

    def contents_text(self) -> str:
        """``grasper ×2, chain3 ×10``, or ``no library design``."""
        return contents_text(self.contents())

    def adoptable(self) -> dict[str, str]:
        """The contained designs' behaviors carried into this one through each embedding (name -> text),
        but for those whose name the design's behaviors already have."""
        taken = set(self.behaviors())
        return {name: text for name, text in self._library()[1].items() if name not in taken}

    def adopt_behavior(self, name: str) -> list[str]:
        """Add an adoptable behavior as an own one, with the adoptable ones it uses by name (one undo
        step); the names added, ``name`` last."""
        offered = self.adoptable()
        if name not in offered:
            raise ModcadError(f"no adoptable behavior '{name}'; the adoptable behaviors are {choices(offered)}")
        added: dict[str, str] = {}
        self._with_uses(name, offered, added)
        self._add_behaviors(added)
        return list(added)

    def adopt_all(self) -> list[str]:
        """Add every adoptable behavior as an own one (one undo step); the names added."""
        offered = self.adoptable()
        if offered:
            self._add_behaviors(offered)
        return list(offered)

    def _with_uses(self, name: str, offered: dict[str, str], added: dict[str, str]) -> None:
        """Into ``added``: the offered behaviors ``name`` uses by name, theirs before them, then ``name``."""
        if name in added:
            return
        tree = language.parse(offered[name])
        used = {".".join(map(str, t.children)) for t in tree.iter_subtrees() if t.data == "name"}
        for other in sorted(used & offered.keys() - {name}):
            self._with_uses(other, offered, added)
        added[name] = offered[name]

    def _library(self) -> tuple[tuple[Contained, ...], dict[str, str]]:
        key = self.draft.structure
        if key not in self._found:
            found = library_contents(self.design)
            offered: dict[str, str] = {}
            for contained in found:
                for name, text in adoptions(load(contained.name), contained.embeddings).items():
                    offered.setdefault(name, text)
            if len(self._found) >= KEPT_CONTENTS:
                del self._found[next(iter(self._found))]
            self._found[key] = (self.draft, found, offered)
        _, found, offered = self._found[key]
        return found, offered

    def run(self, behavior: str) -> Run:
        return execute(self.design, self.design.behavior(behavior), start_state=self.pose)

    def behavior_report(self, behavior: str) -> Report:
        return verify(self.design, behavior)

    def timeline(self, behavior: str) -> tuple[Picture, TimeAxis]:
        """The Gantt timeline of a behavior run from the pose, and where its time axis lies in the picture."""
        return timeline_with_axis(self.run(behavior), title=f"{self.design.name} · {behavior}")

    def simulate(self, behavior: str) -> Simulated:
        """Run a behavior in MuJoCo from the design's default state (seconds of work: a tab runs it in a thread).

        The design is taken when called; changing the session meanwhile does not change the run.
        """
        design = self.design
        design.behavior(behavior)  # an unknown behavior is refused before MuJoCo starts
        return simulate_for_playback(design, behavior)

    # --- files --------------------------------------------------------------------------
    def save(self, name: str, *, overwrite: bool = False) -> Path:
        """Write the design to ``workspace/NAME.yaml`` (atomically); refuses to overwrite unless asked."""
        stem = name[:-5] if name.endswith(".yaml") else name
        if not NAME.match(stem):
            raise ModcadError(
                f"file name '{name}' is not a name: use letters, digits and '_' (it is saved as NAME.yaml in the workspace)"
            )
        target = (self.workspace / f"{stem}.yaml").resolve()
        if target.parent != self.workspace:
            raise ModcadError(f"'{name}' leads outside the workspace {self.workspace}")
        if target.exists() and not overwrite:
            raise ModcadError(f"{target.name} already exists in the workspace; tick 'overwrite' to replace it")
        design = replace(self._posed_draft(), name=stem).build()  # the pose becomes the design's own state
        path = save(design, target, overwrite=overwrite)
        self.draft = replace(self.draft, name=stem)
        return path
