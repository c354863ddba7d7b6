//! The frame of every sentence the paper's instructor says (Figures 3 and 4, sections 2.2 to
//! 4), and of the forms of reference around them, as snapshots of the text `tern language
//! parse` prints: one snapshot a group of sentences. Errors are snapshots too, with the
//! message and the pointer under the sentence.

use tern_language::{Frame, Lexicon, Message, parse};

const FIGURE_3_TASK_COMMANDS: &[&str] = &[
    "Discard the package",
    "Deliver the package to Alice",
    "Fetch a stapler",
    "Fetch a stapler from the office",
    "Take the stapler to the main office",
    "Tell Charlie a message",
    "Serve Bob",
    "Guide Bob",
    "Greet Alice",
];

const FIGURE_3_TASK_GOALS: &[&str] = &[
    "The goal is that the package is in the trash",
    "The goal is that Alice is holding the package",
    "The goal is that the stapler is in the starting location",
    "The goal is that the stapler is in the main office",
    "The goal is that Charlie heard the message",
    "The goal is that Bob is holding the desired drink",
    "The goal is that you are in the desired location",
    "The goal is that Alice heard the welcome message",
];

const FIGURE_3_GOALS_AS_STATEMENTS: &[&str] = &[
    "The package is in the trash",
    "Alice is holding the package",
    "The stapler is in the starting location",
    "The stapler is in the main office",
    "Charlie heard the message",
    "Bob is holding the desired drink",
    "You are in the desired location",
    "Alice heard the welcome message",
];

const FIGURE_4_DIALOGUES: &[&str] = &[
    // Deliver.
    "Deliver the package to Alice.",
    "The goal is that Alice is holding the package.",
    "Think of an office of Alice.",
    // Fetch.
    "Fetch a stapler.",
    "The goal is that the stapler is in the starting location.",
    "Remember the current location as the starting location.",
    "Recall the stapler in a location.",
    // Guide.
    "Guide Bob.",
    "The goal is that you are in the desired location.",
    "Ask 'Where do you want to go?'",
    "The kitchen.",
    "Remember the answer as the desired location.",
];

const SECTIONS_3_AND_4_INSTRUCTIONS: &[&str] = &[
    "Recall Alice in a location.",
    "Think of the office of Bob.",
    "The office of Alice is the main office.",
    "The red box is in the conference room",
    "Go to the main office",
    "Turn around.",
    "Here it is",
    "I don't know",
    "The soda is in the kitchen",
    "Think of the storage location of sodas",
    "Explore until you see the soda.",
    "Scan until you see the soda",
    "You are in the kitchen",
    "Serve Bob",
    "The soda",
    "The goal is that Bob is holding the desired drink",
    "Remember the answer as the desired drink.",
    "Find the stapler",
    "Find a stapler from the office",
    "The stapler is in the copy room",
];

const ANSWERS: &[&str] = &[
    "The kitchen.",
    "The soda.",
    "The large one",
    "The red one.",
    "The one on the desk",
    "Alice",
    "It",
    "Yes",
    "No.",
];

const FORMS_OF_REFERENCE: &[&str] = &[
    "Pick up it",
    "Pick up this",
    "Pick up that box",
    "Pick up the box",
    "Pick up a box",
    "Pick up these boxes",
    "Go to Bob's office",
    "Go to the office of Bob",
    "Go to her office",
    "Find the box that is in the kitchen",
    "Pick up the box on the desk",
    "Put the package on the desk",
    "Put down the package next to the desk",
    "Give the package to Alice",
    "Give Alice the package",
    "Deliver the box that is in the kitchen to Alice",
    "Find the favorite mug of Alice",
    "Say 'hello' to Bob",
    "Explore until the soda is visible",
    "The box is not in the kitchen",
    "It's in the kitchen",
    "Please go to the lab",
];

const NEW_WORDS: &[&str] = &[
    "Deliver the package to Dave",
    "Fetch a flurb",
    "Bring Bob's favorite drink to the lounge",
    "Water the plant",
    "Dave is in the kitchen",
];

const SENTENCES_THAT_DO_NOT_PARSE: &[&str] = &[
    "Deliver the flurb package",
    "Deliver the",
    "Go to",
    "The box is",
    "Find the red",
    "Alice flurbs the package",
    "Ask 'Where do you want to go?",
    "Deliver the package to Alice and go",
    "Find the box §",
    "What is the goal?",
    "?",
];

/// Each sentence's frame as text, one after the other; a sentence that does not parse makes
/// the test fail with its error.
fn frames(sentences: &[&str]) -> String {
    let mut text = String::new();
    for sentence in sentences {
        match parse(sentence) {
            Ok(frame) => {
                check_json_round_trip(&frame);
                text.push_str(&frame.to_text());
                text.push('\n');
            }
            Err(error) => panic!("{error}\n{}", error.pointer().unwrap_or_default()),
        }
    }
    text
}

/// Each sentence's error: the message and the pointer.
fn errors(sentences: &[&str]) -> String {
    let mut text = String::new();
    for sentence in sentences {
        match parse(sentence) {
            Ok(frame) => panic!("{sentence:?} parses:\n{}", frame.to_text()),
            Err(error) => {
                text.push_str(&format!("{sentence:?}\n{error}\n"));
                if let Some(pointer) = error.pointer() {
                    text.push_str(&pointer);
                    text.push('\n');
                }
                text.push('\n');
            }
        }
    }
    text
}

fn check_json_round_trip(frame: &Frame) {
    let json = serde_json::to_string(frame).expect("a frame serialises");
    let back: Frame = serde_json::from_str(&json).expect("a frame's JSON reads back");
    assert_eq!(&back, frame, "{json}");
}

#[test]
fn figure_3_task_commands() {
    insta::assert_snapshot!(frames(FIGURE_3_TASK_COMMANDS));
}

#[test]
fn figure_3_task_goals() {
    insta::assert_snapshot!(frames(FIGURE_3_TASK_GOALS));
}

#[test]
fn figure_3_goals_as_statements() {
    insta::assert_snapshot!(frames(FIGURE_3_GOALS_AS_STATEMENTS));
}

#[test]
fn figure_4_dialogues() {
    insta::assert_snapshot!(frames(FIGURE_4_DIALOGUES));
}

#[test]
fn sections_3_and_4_instructions() {
    insta::assert_snapshot!(frames(SECTIONS_3_AND_4_INSTRUCTIONS));
}

#[test]
fn answers() {
    insta::assert_snapshot!(frames(ANSWERS));
}

#[test]
fn forms_of_reference() {
    insta::assert_snapshot!(frames(FORMS_OF_REFERENCE));
}

#[test]
fn new_words() {
    insta::assert_snapshot!(frames(NEW_WORDS));
}

#[test]
fn sentences_that_do_not_parse() {
    insta::assert_snapshot!(errors(SENTENCES_THAT_DO_NOT_PARSE));
}

#[test]
fn an_empty_sentence_is_an_error_that_names_no_word() {
    let error = parse("   ").expect_err("nothing to parse");
    assert_eq!(error.to_string(), "there is no sentence to understand");
    assert_eq!(error.word(), None);
}

#[test]
fn another_lexicon_knows_other_words() {
    let lexicon = Lexicon::from_toml(
        r#"
        nouns = ["flurb", "package"]
        prepositions = ["to"]
        names = ["Alice"]
        [verbs]
        deliver = { prepositions = ["to"] }
        "#,
    )
    .expect("the lexicon is valid");
    let frame = lexicon.parse("Deliver the flurb package to Alice").expect("flurb is a noun here");
    let Message::Command(command) = frame.message else { panic!("a command: {frame:?}") };
    assert!(!command.new_verb);
    let object = command.object.expect("an object");
    assert_eq!(
        (object.adjectives, object.noun),
        (vec!["flurb".to_owned()], Some("package".into()))
    );
}

#[test]
fn lexicon_errors_name_the_entry() {
    let grammar_word = Lexicon::from_toml(r#"nouns = ["the"]"#).expect_err("the is the grammar's");
    assert_eq!(
        grammar_word.to_string(),
        "the lexicon's nouns entry \"the\" is refused: \"the\" is a word of the grammar, not of \
         the lexicon"
    );
    let preposition = Lexicon::from_toml("[verbs]\ngo = { prepositions = [\"to\"] }\n")
        .expect_err("to is not a preposition of this lexicon");
    assert!(
        preposition.to_string().contains("\"to\" is not among the prepositions"),
        "{preposition}"
    );
    let unknown_field =
        Lexicon::from_toml("nouns = []\nverb = {}\n").expect_err("verb is no field");
    assert!(unknown_field.to_string().contains("line 2"), "{unknown_field}");
}
