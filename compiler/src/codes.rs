//! The codes of the compiler's diagnostics. docs/LANGUAGE.md lists each with an example.

pub const NO_CONDITIONS: &str = "E1001";
/// No positive condition tests `state` (or `impasse`); it need not be the first.
pub const NO_STATE_TEST: &str = "E1002";
pub const UNCONNECTED_CONDITION: &str = "E1003";
/// A variable the right-hand side uses is bound only inside a negation: a warning, since the
/// right-hand side makes a new identifier for it, as Soar does.
pub const RHS_VARIABLE_IN_NEGATION: &str = "W1004";
pub const RELATION_ON_UNBOUND_VARIABLE: &str = "E1005";
pub const UNKNOWN_FUNCTION: &str = "E1006";
pub const WRONG_ARITY: &str = "E1007";
pub const FUNCTION_NOT_A_VALUE: &str = "E1008";
/// A binary preference (`> <x>`, `< <x>`, `= <x>`) on an attribute other than `^operator`.
pub const PREFERENCE_ON_NON_OPERATOR: &str = "E1009";
pub const ACTION_ID_NOT_VARIABLE: &str = "E1010";
pub const UNCONNECTED_ACTION: &str = "E1011";
pub const LTI_TEST_NEEDS_VARIABLE: &str = "E1012";
pub const LITERAL_IDENTIFIER: &str = "E1013";
pub const CONFLICTING_SUPPORT: &str = "W1014";
pub const DUPLICATE_NAME: &str = "W1015";
pub const FUNCTION_NOT_AN_ACTION: &str = "E1016";
pub const EMPTY_NEGATION: &str = "E1017";
/// A note, not an error: a rule that tests and does exactly what a loaded rule does, under
/// another name, is not added (the loader reports it; the network finds it).
pub const DUPLICATE_RULE: &str = "N1018";
/// `excise` names no loaded rule (reported by the command layer).
pub const UNKNOWN_EXCISE: &str = "W1019";
/// A unary preference other than `+` and `-` on an attribute other than `^operator`: Soar
/// ignores it with a warning, and the value keeps its acceptable preference.
pub const NON_OPERATOR_PREFERENCE_IGNORED: &str = "W1020";
