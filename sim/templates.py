"""The setter's sentence templates per instruction kind, shared by `sim.phrasing.render` and `parse`.

Slots: {X} the target, {Y} the reference, {L} the row or group members, {P} a position phrase ("behind me"),
{A} an arrangement phrase ("in a circle"). The first template of each probe kind (go, lift, position, colour,
existence, count) is the probe task's own phrasing (paper, appendix "Scripted Probe Tasks"); the other kinds'
templates and the rest are ours, variations in the spirit of the human instructions. "Do two things in a
row" joins two rendered instructions with a connector (`PAIR_CONNECTORS`). Parse reads the render templates first, then the parse-only ones
(phrasings humans use that we do not render). Every template word must be a vocabulary word (tests check
this).
"""

from __future__ import annotations

# The first template of each probe kind is the probe task's own phrasing (paper, "Scripted Probe Tasks").
TEMPLATES: dict[str, tuple[str, ...]] = {
    "go": (
        "go near {X}",
        "go to {X}",
        "walk to {X}",
        "walk over to {X}",
        "move to {X}",
        "go over to {X}",
        "run to {X}",
        "go towards {X}",
        "find {X} and go to it",
    ),
    "lift": (
        "lift {X}",
        "pick up {X}",
        "pick {X} up",
        "lift up {X}",
        "grab {X} and lift it",
        "raise {X}",
        "hold {X} up in the air",
    ),
    "position": (
        "put {X} near {Y}",
        "place {X} near {Y}",
        "move {X} near {Y}",
        "put {X} next to {Y}",
        "position {X} near {Y}",
        "take {X} to {Y}",
        "put {X} close to {Y}",
        "place {X} beside {Y}",
    ),
    "put_on": (
        "put {X} on {Y}",
        "put {X} on top of {Y}",
        "place {X} on {Y}",
        "place {X} onto {Y}",
        "put {X} onto {Y}",
        "set {X} on top of {Y}",
        "move {X} onto {Y}",
        "put {X} in {Y}",
        "put {X} inside {Y}",
    ),
    "put_under": (
        "put {X} under {Y}",
        "put {X} underneath {Y}",
        "place {X} beneath {Y}",
        "put {X} below {Y}",
        "hide {X} under {Y}",
        "move {X} underneath {Y}",
    ),
    "touch": (
        "touch {Y} with {X}",
        "touch {Y} using {X}",
        "use {X} to touch {Y}",
        "take {X} and touch {Y} with it",
        "pick up {X} and touch {Y} with it",
        "hit {Y} with {X}",
    ),
    "bring": (
        "bring me {X}",
        "bring {X} to me",
        "get me {X}",
        "give me {X}",
        "bring {X} here",
        "bring {X} over to me",
        "come here with {X}",
    ),
    "row": (
        "put {L} in a row",
        "make a row with {L}",
        "line up {L}",
        "place {L} in a line",
        "arrange {L} in a row",
        "put {L} in a straight line",
        "make a line with {L}",
    ),
    "position_yourself": (
        "stand {P}",
        "go stand {P}",
        "position yourself {P}",
        "come and stand {P}",
        "go {P}",
    ),
    "colour": (
        "what colour is {X}",
        "what is the colour of {X}",
        "tell me the colour of {X}",
        "which colour is {X}",
        "what colour does {X} have",
        "can you tell me what colour {X} is",
    ),
    "existence": (
        "is there {X} in the room",
        "is there {X} anywhere",
        "is there {X} here",
        "does the room have {X}",
        "are there any {X} in the room",
        "is there {X} somewhere in the room",
    ),
    "count": (
        "how many {X} are there in the room",
        "how many {X} are there",
        "how many {X} are in the room",
        "count the {X}",
        "tell me how many {X} there are",
        "what is the number of {X} in the room",
        "count how many {X} are in the room",
    ),
    # Push object: with {Y} when the setter names the other object, without it when any will do.
    "push": (
        "push {X} with {Y}",
        "push {X} using {Y}",
        "use {Y} to push {X}",
        "push {X} around with {Y}",
        "take {Y} and push {X} with it",
        "push {X} around",
        "use another toy to push {X}",
        "give {X} a push",
        "push {X} along the floor",
    ),
    "arrange": (
        "arrange {L} {A}",
        "move {L} {A}",
        "can you arrange {L} {A}",
        "set up {L} {A}",
        "put {L} {A}",
    ),
    "say_what_you_see": (
        "what do you see",
        "tell me what you see",
        "what are you looking at",
        "what can you see right now",
        "say what you see",
        "tell me what you are looking at",
        "what do you notice",
    ),
    "describe_location": (
        "where is {X}",
        "tell me where {X} is",
        "can you tell me where {X} is",
        "describe where {X} is",
        "where can i find {X}",
    ),
    "freestyle": (
        "play with {X}",
        "do something with {X}",
        "show me what you can do with {X}",
        "pick up {X} and walk around with it",
        "do whatever you like with {X}",
    ),
}
ARRANGEMENT_PHRASES: dict[str, tuple[str, ...]] = {
    "line": ("in a line", "so they make a line", "along a line"),
    "cluster": ("together", "in a group", "close together", "all together in a group"),
    "circle": ("in a circle", "in a circle shape", "round in a circle"),
    "side_by_side": ("side by side", "next to each other", "beside each other"),
}
"""Arrangement -> words for the {A} slot (ours; "in a row" and "in a straight line" stay with make a row)."""
PAIR_CONNECTORS: tuple[tuple[str, str], ...] = (
    ("", " and then "),
    ("first ", " and then "),
    ("", " then "),
    ("first ", " then "),
    ("", " and after that "),
)
"""(before the first part, between the parts) of "do two things in a row" (ours)."""
PARSE_ONLY_TEMPLATES: dict[str, tuple[str, ...]] = {
    "go": ("go {X}", "walk {X}", "stand near {X}", "go close to {X}", "go next to {X}", "get close to {X}"),
    "lift": ("hold up {X}", "pick {X}", "grab {X}", "elevate {X}", "carry {X}"),
    "position": ("bring {X} near {Y}", "put {X} beside {Y}", "move {X} next to {Y}", "move {X} close to {Y}"),
    "put_on": (
        "put {X} in {Y}",
        "put {X} inside {Y}",
        "put {X} into {Y}",
        "place {X} in {Y}",
        "set {X} on {Y}",
    ),
    "touch": ("touch {Y} with {X}",),
    "bring": ("give {X} to me", "bring {X}"),
    "count": ("count {X}", "how many {X} can you count", "how many {X}"),
    "existence": ("is there {X}", "are there {X}", "do you see {X} in the room"),
    "colour": ("color of {X}", "what color {X}"),
    "describe_location": ("where {X}", "where is {X} now", "where is {X} in the room"),
    "say_what_you_see": ("what you see", "what do you see now", "what can you see"),
    "push": ("push {X}", "push {X} with something", "push {X} with another object"),
}
MODIFIER_TEMPLATES: dict[tuple[str, str], tuple[str, ...]] = {
    ("go", "use proximity words"): ("go near {X}", "go close to {X}", "go next to {X}", "stand near {X}"),
    ("position", "use proximity words"): ("put {X} near {Y}", "put {X} next to {Y}", "put {X} close to {Y}"),
    ("put_on", "use vertical position words"): ("put {X} on top of {Y}", "set {X} on top of {Y}"),
    ("put_under", "use vertical position words"): ("put {X} underneath {Y}", "place {X} beneath {Y}"),
}
"""Templates a modifier prefers; kinds and modifiers not listed use `TEMPLATES`."""
