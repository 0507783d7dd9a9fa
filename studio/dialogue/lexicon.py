"""The scene-independent English of teaching a pick-and-place: function words, verbs, intents.

Everything that names a *thing* comes from the scene (see :mod:`studio.dialogue.vocabulary`);
this module holds only the words that mean the same in every work cell: how people
ask, confirm, correct, point ("this", "there"), and say how hard to grip or how to
release. Phrases are tuples of tokens as :func:`studio.dialogue.tokens.tokenize` produces
them (contractions already expanded: "that's" -> "that is").
"""

from __future__ import annotations

Phrase = tuple[str, ...]


def phrases(*texts: str) -> tuple[Phrase, ...]:
    """Write phrase lists as plain strings; longest first so that matching is greedy."""
    return tuple(sorted((tuple(t.split()) for t in texts), key=len, reverse=True))


#: Said to be polite or to buy time; dropped before anything else is read.
FILLERS = phrases(
    "please",
    "pls",
    "plz",
    "kindly",
    "um",
    "umm",
    "uh",
    "uhh",
    "er",
    "erm",
    "hmm",
    "hm",
    "uhm",
    "ah",
    "oh",
    "hey",
    "hi",
    "hello",
    "robot",
    "dear robot",
    "thanks",
    "thank you",
    "cheers",
    "just",
    "maybe",
    "now",
    "then",
    "so",
    "well",
    "actually",
    "basically",
    "alright",
    "all right",
    "could you",
    "can you",
    "would you",
    "will you",
    "would you mind",
    "could you please",
    "can you please",
    "i want you to",
    "i would like you to",
    "i need you to",
    "i d like you to",
    "i would like to",
    "be so kind and",
    "be so kind as to",
    "go and",
    "try to",
    "quickly",
    "if you can",
    "if you could",
    "if possible",
    "you should",
    "you can",
    "you could",
    "i want to",
    "lets",
    "let us",
    "ok so",
    "okay so",
    "right away",
    "real quick",
    "mate",
    "buddy",
    "now then",
    "i think",
    "i guess",
    "again",
    "oops",
    "whoops",
    "thx",
    "ty",
    "yo",
    "ok now",
    "okay now",
    "how about",
    "what about",
    "let us try",
)

#: Opening words that answer a Confirm with yes. "right" only counts when alone or first.
CONFIRM = phrases(
    "yes",
    "yeah",
    "yea",
    "yep",
    "yup",
    "ya",
    "yes please",
    "correct",
    "exactly",
    "affirmative",
    "indeed",
    "absolutely",
    "definitely",
    "that is it",
    "that is right",
    "that is correct",
    "that is the one",
    "this is it",
    "this is the one",
    "that one is right",
    "that is fine",
    "uh huh",
    "right",
    "precisely",
    "you got it",
    "spot on",
    "that is good",
    "that is perfect",
    "bingo",
    "true",
    "of course",
    "certainly",
)
#: Weak yes-words: a confirmation only when nothing else is said ("ok, put it in the box" teaches).
WEAK_CONFIRM = phrases(
    "ok",
    "okay",
    "k",
    "kk",
    "okey",
    "okie",
    "sure",
    "fine",
    "good",
    "great",
    "perfect",
    "nice",
    "cool",
    "alright",
    "all right",
    "looks good",
    "sounds good",
    "good job",
    "well done",
    "that works",
)

#: Opening words (or whole answers) that reject the candidate shown.
REJECT = phrases(
    "no",
    "nope",
    "nah",
    "wrong",
    "wrong one",
    "not that one",
    "not this one",
    "not that",
    "not this",
    "incorrect",
    "that is wrong",
    "that is not it",
    "that is not right",
    "that is not the one",
    "not the right one",
    "negative",
    "no way",
    "not quite",
    "the other one",
    "other one",
    "that is incorrect",
    "not it",
    "no no",
    "wrong object",
    "wrong one",
    "that is the wrong one",
    "not correct",
    "that is not what i meant",
    "that is not the right one",
    "not that thing",
    "not the one i meant",
    "other",
    "another one",
    "a different one",
    "different one",
    "the next one",
    "next one",
    "try another",
    "try another one",
    "wrong thing",
    "not what i wanted",
    "that is not the one",
)


def combinations(leads: str, tails: str) -> tuple[str, ...]:
    """Every lead followed by every tail ('|'-separated; an empty tail is the lead alone): people
    combine a command word with a time or a target freely ("hold on a sec", "undo the last step")."""
    return tuple(f"{a} {b}".strip() for a in leads.split("|") for b in tails.split("|"))


#: Marks of a correction in mid-utterance: "put it in the box, I mean the tray".
SELF_CORRECTIONS = phrases(
    "sorry",
    "i mean",
    "i meant",
    "or rather",
    "no wait",
    "no sorry",
    "sorry i mean",
    "make that",
    "correction",
    "scratch that",
    "i mean to say",
    "no i mean",
    "no i meant",
)

#: Whole-utterance commands: intent -> phrases. A phrase counts when it covers the utterance
#: (up to fillers) or leads it with nothing teachable after it.
COMMANDS: dict[str, tuple[Phrase, ...]] = {
    "preview": phrases(
        "show me",
        "show me first",
        "show me the plan",
        "show me the path",
        "show me how",
        "preview",
        "preview it",
        "let me see the plan",
    ),
    "stop": phrases(
        "stop",
        "halt",
        "freeze",
        "abort",
        "pause",
        "hold on",
        "wait",
        "stop it",
        "stop now",
        "stop moving",
        "emergency stop",
        "do not move",
        "stay",
        "stop stop",
        "cancel",
        "hold it right there",
        "whoa",
        "stop right there",
        "stop the robot",
        "stop the task",
        "stop that",
        "stop everything",
        "not so fast",
        *combinations(
            "wait|hold on|hang on|stop|just wait|please wait|wait up",
            "|a second|a sec|a minute|a moment|a bit|one second|one moment|for a second|for a moment",
        ),
        "one moment",
        "one second",
        "just a second",
        "just a moment",
        "just a sec",
        "hang on",
    ),
    "reset": phrases(
        "reset",
        "start over",
        "start again",
        "restart",
        "begin again",
        "from scratch",
        "start from scratch",
        "forget everything",
        "clear everything",
        "clear all",
        "new task",
        "start from the beginning",
        "let us start over",
        "reset everything",
        "reset the task",
        "wipe everything",
        "forget it all",
        "start a new task",
        "do over",
        "begin anew",
        "reset all",
        "clear",
        "clear it all",
        "forget all that",
        "forget all of that",
        "wipe it",
        "start fresh",
        "let us start again",
        "let us begin again",
        "let us start from scratch",
        "let us reset",
        "let us start over again",
        "start all over",
        "start all over again",
        "from the beginning",
        "back to the start",
        "new start",
    ),
    "undo": phrases(
        "undo",
        "undo that",
        "forget that",
        "scratch that",
        "take that back",
        "go back",
        "never mind",
        "cancel that",
        "revert",
        "revert that",
        "delete that",
        "remove that",
        "undo the last",
        "undo last",
        "undo the last step",
        "forget the last",
        "forget the last one",
        "forget what i just said",
        "that was a mistake",
        "forget it",
        "back",
        "step back",
        "one step back",
        "ignore that",
        "disregard that",
        "strike that",
        "not what i meant",
        "undo it",
        "delete the last",
        *combinations(
            "undo|remove|delete|forget|cancel|revert|take back",
            "the last|the last one|the last step|the last thing|the last parameter|my last|"
            "the previous one|the previous step|that last step|that last one|the last change|"
            "your last|my last one|what i just said|the last instruction|the last command",
        ),
        "go back a step",
        "step back one",
        "back one step",
        "take that last bit back",
    ),
    "status": phrases(
        "status",
        "what do you know",
        "what have you learned",
        "what have you learnt",
        "what did i teach you",
        "what is missing",
        "what do you need",
        "what do you still need",
        "what is left",
        "where are we",
        "what is the status",
        "tell me what you know",
        "what is next",
        "summary",
        "what do you have",
        "what have i told you",
        "what have i taught you",
        "what do you know so far",
        "what else do you need",
        "what is the plan",
        "what are you doing",
        "what is your state",
        "what do you remember",
        "what have you got",
        "show me what you know",
        "what is still missing",
        "recap",
        "progress",
        "what did you learn",
        "what do you need from me",
        "what did i tell you",
        "what are we doing",
        "what have we done",
        "where are we at",
        "what do you have so far",
        "what is your status",
        "what else",
        "anything else",
        "are we done",
        "is that everything",
        "what is set",
        "what have i set",
        "what do you still need to know",
        "what do you need to know",
        "what now",
        "what are you missing",
        "what do you know already",
        "status report",
        "show the status",
        "show status",
    ),
    "help": phrases(
        "help",
        "help me",
        "what can i say",
        "what can you do",
        "how does this work",
        "how do i",
        "i need help",
        "commands",
        "what should i do",
        "instructions",
        "i am lost",
        "how do i teach you",
        "what do i do",
        "what can i do",
        "how does it work",
        "how do i use this",
        "show me the commands",
        "what are the options",
        "options",
        "i do not understand",
        "how can i teach you",
        "explain",
        "i am confused",
        "tutorial",
        "what do i say",
        "i do not know what to say",
        "i do not know what to do",
        "how do i use you",
        "what commands are there",
        "what commands do you know",
        "how does this work",
        "what can i tell you",
        "help please",
        "can you help",
        "can you help me",
        "i am stuck",
        "what are my options",
        "how do i do this",
        "i do not get it",
        "how do you work",
    ),
    "execute": phrases(
        "go",
        "go ahead",
        "do it",
        "start",
        "run",
        "run it",
        "run the task",
        "execute",
        "execute it",
        "execute the task",
        "perform",
        "perform the task",
        "proceed",
        "let us go",
        "begin",
        "carry on",
        "do the task",
        "try it",
        "do your thing",
        "carry it out",
        "make it so",
        "start the task",
        "start now",
        "let us do it",
        "off you go",
        "go for it",
        "engage",
        "do it now",
        "go now",
        "run now",
        "you can start",
        "you may start",
        "you can go",
        "you may proceed",
        "show me",
        "action",
        "play",
        "get going",
        "get to work",
        "start working",
        "lets go",
        "go on",
        "continue",
        "do that",
        "execute now",
        "run the program",
        "start the program",
        "pick and place",
        "do the pick and place",
        "move it now",
        "please proceed",
        "begin the task",
        "do it please",
        "perform it",
        "now go",
        "go do it",
        "ready go",
        "let us see it",
        "try it out",
        "give it a try",
        "give it a go",
        "have a go",
        "let us do this",
        "do this",
        "let us begin",
        "let us start",
        "let us roll",
        "here we go",
        "perform the pick and place",
        "execute the pick and place",
        "run the pick and place",
        "start the pick and place",
        "you can begin",
        "go now please",
        "ok go ahead",
        "start it",
        "begin now",
        "show me how you do it",
        "do your job",
    ),
}

#: A first word that says the intent whatever follows ("undo the last one", "stop moving the arm").
LEADING_COMMANDS: dict[str, str] = {
    "undo": "undo",
    "revert": "undo",
    "reset": "reset",
    "restart": "reset",
    "abort": "stop",
    "halt": "stop",
    "freeze": "stop",
    "stop": "stop",
    "execute": "execute",
    "perform": "execute",
    "status": "status",
}

#: Cues of a question about the dialogue itself, when nothing teachable was said.
HELP_CUES = phrases(
    "help",
    "how do i",
    "how does",
    "how can i",
    "what can i",
    "what can you",
    "what should i",
    "what do i",
    "commands",
    "instructions",
    "confused",
    "lost",
    "i do not know",
    "i do not understand",
    "no idea",
    "tutorial",
    "manual",
)
STATUS_CUES = phrases(
    "status",
    "missing",
    "progress",
    "summary",
    "recap",
    "what do you know",
    "what do you need",
    "what have you",
    "what did you",
    "what have i",
    "what did i",
    "what is left",
    "what else",
    "so far",
    "still need",
)

#: Verbs whose subject is the Object: "this goes in the drawer", "it belongs on the shelf".
SUBJECT_VERBS = frozenset("goes belongs belong fits".split())
#: Harming a thing: negated ("don't crush it") they ask for a soft grip.
CRUSH_WORDS = frozenset(
    "crush crushing squash squashing squish squishing break breaking damage damaging crack "
    "cracking dent denting hurt deform deforming pinch".split()
)
#: Degree words: "too hard", "so tight" after a negation ask for less force.
TOO = frozenset("too so very that overly".split())
#: Words that intensify a position or size word ("the very left", "the far right", "the most left").
INTENSIFIERS = frozenset("very far most really extreme".split())

#: Verbs whose noun phrase is the Object (the thing to grasp).
PICK_VERBS = frozenset(
    "pick grab take get fetch grasp grip hold collect seize lift select choose use retrieve snatch pickup "
    "raise clutch nab squeeze catch".split()
)
#: Verbs that move the Object to a Destination (the noun phrase after them is still the Object).
PLACE_VERBS = frozenset(
    "put place set lay drop move bring carry transfer deliver toss throw dump stack load insert stick store "
    "leave deposit release return position lower shift slide relocate transport pop chuck drag haul let".split()
)
#: Verbs of hand-over: "give me X", "hand it over" give the person as Destination.
GIVE_VERBS = frozenset("give hand pass bring fetch get".split())
#: Verbs that mean the object falls: Release "drop".
DROP_VERBS = frozenset("drop toss throw dump chuck".split())
#: Verbs whose clause a gentle adverb turns into Release "place" rather than a soft grip.
RELEASE_VERBS = frozenset(
    "put place set lay lower release leave deposit position move bring carry transfer deliver return "
    "insert store stack slide".split()
)
#: Verbs that mean Release "place" by themselves ("lower it into the box").
PLACING_VERBS = frozenset("lower lay".split())
#: Verb particles to skip after a verb ("pick up", "put down", "hand over").
PARTICLES = frozenset("up down away out off back over".split())

#: Prepositions that introduce the Destination.
DEST_PREPS = phrases(
    "in",
    "into",
    "inside",
    "inside of",
    "on",
    "onto",
    "on top of",
    "to",
    "towards",
    "toward",
    "over to",
    "in to",
    "on to",
    "at",
    "within",
    "down in",
    "down on",
    "over",
    "atop",
    "up on",
    "all the way to",
    "back in",
    "back into",
    "back on",
    "back to",
    "in the direction of",
)
#: Every word of a Destination preposition ("on top of" is one preposition, not three).
DEST_PREP_WORDS = frozenset(w for p in DEST_PREPS for w in p)
#: Prepositions that introduce where the Object is now ("the cube from the tray").
SOURCE_PREPS = phrases(
    "from",
    "out of",
    "off",
    "off of",
    "that is in",
    "that is on",
    "which is in",
    "which is on",
    "sitting in",
    "sitting on",
    "lying in",
    "lying on",
)

DETERMINERS = frozenset("the a an some any my your its that this these those yon".split())
DEICTIC_DETERMINERS = frozenset("this that these those".split())
#: Pronouns that stand for the Object (a pointing gesture, or the object already named).
OBJECT_PRONOUNS = frozenset("it them this that these those".split())
#: Words that stand for a place pointed at.
PLACE_DEIXIS = phrases(
    "here",
    "there",
    "over there",
    "over here",
    "right there",
    "right here",
    "this place",
    "that place",
    "this spot",
    "that spot",
    "this position",
    "that position",
    "this location",
    "that location",
    "down there",
    "down here",
    "in there",
    "in here",
)
#: Generic heads: "the red one", "that thing".
GENERIC_HEADS = frozenset(
    "one ones thing things object objects item items piece stuff toy tool tools".split()
)
#: Asking for a thing for oneself: read as "give me" ("can I have the ball?").
HANDOVER_REQUESTS = phrases(
    "can i have",
    "could i have",
    "may i have",
    "can i get",
    "could i get",
    "may i get",
    "i would like",
    "i would like to have",
    "can you give me",
    "i want to have",
)
#: The person as a Destination.
PERSON_WORDS = phrases(
    "me",
    "myself",
    "my hand",
    "my hands",
    "us",
    "the person",
    "the human",
    "the user",
    "the operator",
    "him",
    "her",
)
#: The robot as a landmark ("the one nearest to you").
ROBOT_WORDS = phrases("you", "yourself", "the robot", "your base", "the arm", "your arm")
#: "robot" after a relation word is the landmark, not a filler to drop ("the fruit nearest the robot").
ROBOT_LANDMARKS = phrases(
    *(
        f"{rel} {det} robot"
        for rel in (
            "nearest",
            "closest",
            "near",
            "nearer",
            "closer",
            "to",
            "from",
            "by",
            "beside",
            "of",
            "behind",
        )
        for det in ("the",)
    )
)

NEGATIONS = frozenset("not never".split())
CLAUSE_BREAKS = frozenset(", . ; ! ? and but".split())

#: Colour words known in general, so that "the purple cube" is read as a colour even when
#: no twin is purple (and then relaxed rather than ignored).
COLOURS = frozenset(
    "red blue green yellow white black brown grey gray orange purple violet pink silver gold golden "
    "wooden wood beige turquoise cyan magenta teal navy maroon clear transparent metal metallic tan cream "
    "dark light bright pale lime olive".split()
)
COLOUR_ALIASES = {
    "gray": "grey",
    "wood": "wooden",
    "golden": "gold",
    "metallic": "silver",
    "metal": "silver",
    "transparent": "clear",
    "violet": "purple",
}
#: Size words -> (measure, wanted extreme).
SIZES = {
    "small": ("volume", "min"),
    "smaller": ("volume", "min"),
    "smallest": ("volume", "min"),
    "little": ("volume", "min"),
    "tiny": ("volume", "min"),
    "mini": ("volume", "min"),
    "wee": ("volume", "min"),
    "big": ("volume", "max"),
    "bigger": ("volume", "max"),
    "biggest": ("volume", "max"),
    "large": ("volume", "max"),
    "larger": ("volume", "max"),
    "largest": ("volume", "max"),
    "huge": ("volume", "max"),
    "giant": ("volume", "max"),
    "tall": ("height", "max"),
    "taller": ("height", "max"),
    "tallest": ("height", "max"),
    "short": ("length", "min"),
    "shorter": ("length", "min"),
    "shortest": ("length", "min"),
    "long": ("length", "max"),
    "longer": ("length", "max"),
    "longest": ("length", "max"),
    "flat": ("height", "min"),
    "flatter": ("height", "min"),
    "low": ("height", "min"),
}
#: Shape words -> {scene shape: how well it fits}.
SHAPES: dict[str, dict[str, float]] = {
    "round": {"sphere": 1.0, "cylinder": 0.6},
    "spherical": {"sphere": 1.0},
    "ball": {"sphere": 1.0},
    "square": {"box": 1.0},
    "cubic": {"box": 1.0},
    "boxy": {"box": 1.0},
    "rectangular": {"box": 1.0},
    "cylindrical": {"cylinder": 1.0},
    "tube": {"cylinder": 1.0},
    "angular": {"box": 1.0},
}
ORDINALS = {
    "first": 1,
    "1st": 1,
    "second": 2,
    "2nd": 2,
    "third": 3,
    "3rd": 3,
    "fourth": 4,
    "4th": 4,
    "fifth": 5,
    "5th": 5,
    "last": -1,
}

#: Whose view left/right/front/back are from: the person's by default, the robot's when asked.
PERSPECTIVES = {
    "robot": phrases(
        *combinations(
            "seen from|as seen from|from|looking from|viewed from",
            "you|your side|your view|your point of view|your perspective|your position|"
            "the robot|the robot side|the robot view|the robot point of view|"
            "the robot perspective|where you are|where you stand",
        ),
        "from where you are standing",
        "as you see it",
        "the way you see it",
    ),
    "person": phrases(
        *combinations(
            "seen from|as seen from|from|looking from|viewed from",
            "me|my side|my view|my point of view|my perspective|my position|where i am|"
            "where i stand",
        ),
        "from where i am standing",
        "as i see it",
        "the way i see it",
    ),
}

#: Force adverbs (Force in newtons) and where they lean.
GENTLE = frozenset(
    "gently gentle softly soft lightly light loosely delicately tenderly careful carefully "
    "slowly cautiously lighter softer weaker".split()
)
FIRM = frozenset(
    "firmly firm tightly tight hard strongly strong securely forcefully harder tighter stronger".split()
)
GENTLE_FORCE = 8.0
FIRM_FORCE = 40.0
#: Adverbs that, said alone, mean a careful placement rather than a soft grip.
CAREFUL = frozenset("carefully careful cautiously slowly".split())

APPROACHES = {
    "above": phrases(
        "from above",
        "from the top",
        "from top",
        "top down",
        "from overhead",
        "from up",
        "straight down",
        "vertically",
        "from directly above",
        "coming from above",
        "from up above",
        "top grasp",
        "overhead",
    ),
    "side": phrases(
        "from the side",
        "from a side",
        "sideways",
        "from the front",
        "side grasp",
        "horizontally",
        "from one side",
        "side on",
        "from the left side",
        "from the right side",
        "from its side",
        "side",
    ),
}

#: Teaching the guided arm's current pose: "this is the pregrasp", "remember this as the grasp".
POSE_LABELS = {
    "pregrasp": phrases(
        "pregrasp",
        "pre grasp",
        "pre grasp pose",
        "pregrasp pose",
        "pregrasp position",
        "pre grasp position",
        "approach pose",
        "approach position",
        "approach point",
        "approach",
    ),
    "grasp": phrases(
        "grasp",
        "grasp pose",
        "grasp position",
        "grasping pose",
        "grasping position",
        "grasp point",
        "grip position",
        "grip pose",
        "grab position",
        "grasping point",
    ),
    "postgrasp": phrases(
        "postgrasp",
        "post grasp",
        "postgrasp pose",
        "post grasp pose",
        "post grasp position",
        "postgrasp position",
        "lift pose",
        "lift position",
        "retreat pose",
        "retreat position",
    ),
    "destination": phrases(
        "destination",
        "drop off",
        "drop off point",
        "drop off position",
        "target",
        "target position",
        "release position",
        "release point",
        "goal",
        "goal position",
        "place position",
        "destination pose",
        "destination position",
    ),
}
POSE_LEADS = phrases(
    "this is the",
    "this is your",
    "this is my",
    "this is a",
    "this is",
    "that is the",
    "here is the",
    "this will be the",
    "this should be the",
    "remember this as the",
    "remember this as",
    "save this as the",
    "save this as",
    "store this as the",
    "store this as",
    "use this as the",
    "use this as",
    "set this as the",
    "set this as",
    "mark this as the",
    "mark this as",
    "record this as the",
    "record this as",
    "take this as the",
    "take this as",
    "keep this as the",
    "this pose is the",
    "this position is the",
    "this is where the",
    "make this the",
    "remember this pose as the",
    "remember this position as the",
    "save this pose as the",
    "save this position as the",
    "here is your",
    "here is the new",
    "this is the new",
)

#: Lift words: a length said with one of them is the Postgrasp height.
LIFT_WORDS = frozenset(
    "lift raise elevate hoist up high higher height above postgrasp lifted raised".split()
)
LENGTH_UNITS = {
    "m": 1.0,
    "meter": 1.0,
    "meters": 1.0,
    "metre": 1.0,
    "metres": 1.0,
    "cm": 0.01,
    "centimeter": 0.01,
    "centimeters": 0.01,
    "centimetre": 0.01,
    "centimetres": 0.01,
    "cms": 0.01,
    "mm": 0.001,
    "millimeter": 0.001,
    "millimeters": 0.001,
    "millimetre": 0.001,
    "millimetres": 0.001,
    "inch": 0.0254,
    "inches": 0.0254,
    "dm": 0.1,
    "decimeter": 0.1,
    "decimetre": 0.1,
    "decimetres": 0.1,
    "decimeters": 0.1,
    "foot": 0.3048,
    "feet": 0.3048,
    "ft": 0.3048,
}
FORCE_UNITS = frozenset("n newton newtons newtonmeter nt".split())
FORCE_WORDS = frozenset("force strength grip pressure".split())
NUMBER_WORDS = {
    "zero": 0,
    "one": 1,
    "two": 2,
    "three": 3,
    "four": 4,
    "five": 5,
    "six": 6,
    "seven": 7,
    "eight": 8,
    "nine": 9,
    "ten": 10,
    "eleven": 11,
    "twelve": 12,
    "thirteen": 13,
    "fourteen": 14,
    "fifteen": 15,
    "sixteen": 16,
    "seventeen": 17,
    "eighteen": 18,
    "nineteen": 19,
    "twenty": 20,
    "thirty": 30,
    "forty": 40,
    "fifty": 50,
    "sixty": 60,
    "seventy": 70,
    "eighty": 80,
    "ninety": 90,
    "hundred": 100,
    "half": 0.5,
    "a": 1,
    "an": 1,
    "quarter": 0.25,
}

#: Other words a command may contain; known so they are never "corrected" into scene words.
FUNCTION_WORDS = frozenset(
    "i you we he she they is are was be been am do does did to of in on at by for with from up down it "
    "this that these those what where which who how why when there here and or but not no so if as the a an "
    "my your me us our its their them some any all each every one other another more less very too also "
    "can could would will should may might must shall let lets want need like please just now then again "
    "have has had get got make made see look see show tell say said know think go going gone come".split()
)

#: Everyday English the grammar does not need but must not "repair" into a scene word or a
#: command ("apply" is not "apple", "a bit" is not "a bin", "can" in "can I" is no can):
#: a typo is a non-word, so a real word is left as it is, and counts as English, not noise.
ENGLISH = frozenset(
    """
    about above across act add after again against ago ahead air all almost alone along already also always
    amount angle answer anything apply area arm around ask attach away back bad bag bar base be bear beat
    because bed been before began begin behind being bell belt below bend best better between big bit bite
    blank blow board boat body bold bone book boot born both bottle bottom bought bound bow bowl brain brand
    bread brick bring brown build built bump bunch burn busy buy cable call came camera card care carry case
    cast cat catch cause cell chain chair change check child chip city class clean clear click climb clip
    close cloth coat code coin cold colour color come common cook cool copy core corner cost could count
    cover crash cross cry cut dark date day dead deal dear deep desk dial die dirt dish dog done door dot
    double down draw dream dress drink drive dry due dust each ear early earth easy eat edge egg either else
    empty end enough even ever every exit eye face fact fail fair fall far farm fast fat feel feet fell felt
    few field fight file fill film find fine finger finish fire fish fit five fix flag flat floor fly fold
    follow food foot form four free fresh friend full fun game gate gave gear glad glass goal gold gone good
    got grab grand grass great green ground group grow guess hair half hall hand hang happy hard hat head
    hear heart heat heavy held hello hill his hit hole home hook hope horse hot hour house huge idea inch
    iron item job join joke jump junk keep kept key kid kind king knew know lab lady lamp land large last
    late later law lay lead leaf lean learn least led leg less letter level lid life light like line link
    list little live load lock long look loop lose lost lot loud love low luck machine made main make man
    many map mark mat matter may mean meat meet men mess met middle might mile milk mind mine minute miss
    mix mode moment money month moon more morning most mother motor mouse mouth move much must name near
    neat neck need net never new news next nice night nine none noon nor normal nose note nothing notice
    number off office often oil old once only open order other out oven over own page pain paint pair pale
    pan paper park part party pass past path pay peace pen people per pet phone photo pick piece pile pin
    pink pipe place plan plant plastic plate play plug pocket point pole pool poor pop port pot pour power
    press pretty price print pull pump push quick quiet quite race rain ran rare rat rather reach read ready
    real red rest rice rich ride ring rise road rock roll roof room root rope rose round row rub rule run
    safe said sail salt same sand save saw say scale school sea seat second seem seen self sell send sense
    set seven shake shall shape share sharp sheet shell ship shoe shop short shot should show shut sick side
    sign silk sing sink sir sit six size skin sky sleep slip slow small smell smile snow soap sock soft soil
    sold sole some son song soon sort sound soup space speak speed spell spend spin spot spring square stand
    star start state stay steel step stick still stone stood stop store storm story street string strong
    such suit sun sure table tail take talk tall tank tap task taste tea team tell ten tend term test text
    than thank their then thick thin thing think those though three through throw tie till time tin tiny
    tip tire today toe told tone too took tool top total touch tour town toy track trade train trap tree
    trip truck true try tube turn twice type under unit until upon use used user very view voice wait walk
    wall war warm wash watch water wave way wear weather week weight well went were west wet wheel when while
    white whole wide wife wild win wind window wine wing wire wise wish wood word wore work world worry
    worse write wrong yard year yet young zone apple ball box can cup cube mug bin tray
    """.split()
)

#: Frequent words of the languages people around a robot cell may switch to (French, German,
#: Spanish, Italian, Dutch), that English commands never use: with them, a short utterance is
#: not English and is not "repaired" into one ("prends l'orange", "hola").
FOREIGN = frozenset(
    """
    le les des du dans sur avec pour une prends mets prenez mettez est sont pas oui merci bonjour salut
    der die das den dem des und mit bitte nimm nehmen leg lege stell ist nicht ja nein danke hallo auf
    el los las del con por favor pon coge toma gracias hola dame
    il di della nella sulla prendi metti grazie ciao per favore sono
    het een en op neem leg alsjeblieft dank
    """.split()
)
