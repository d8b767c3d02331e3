//! Reading Rust source well enough for the architecture checks: a file's tokens without its
//! comments and literals (so that a word in a doc comment or a string is never mistaken for
//! code), each with its line, and the file's opening `//!` doc.

/// One token of code. Keywords are [`Tok::Ident`]s; a literal keeps no text.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum Tok {
    Ident(String),
    /// `::` or a single punctuation character.
    Punct(&'static str),
    Literal,
    Lifetime,
}

#[derive(Clone, Debug)]
pub struct Token {
    pub tok: Tok,
    pub line: usize,
}

impl Token {
    pub fn is_ident(&self, name: &str) -> bool {
        matches!(&self.tok, Tok::Ident(s) if s == name)
    }

    pub fn is_punct(&self, p: &str) -> bool {
        matches!(self.tok, Tok::Punct(q) if q == p)
    }

    pub fn ident(&self) -> Option<&str> {
        match &self.tok {
            Tok::Ident(s) => Some(s),
            _ => None,
        }
    }
}

const PUNCT: &[&str] = &[
    "{", "}", "(", ")", "[", "]", ";", ",", ".", "*", "!", "#", "$", "=", "<", ">", "&", "|", "+",
    "-", "/", "%", "^", "@", "?", "~", ":",
];

fn is_ident_start(c: char) -> bool {
    c == '_' || c.is_alphabetic()
}

fn is_ident_char(c: char) -> bool {
    c == '_' || c.is_alphanumeric()
}

/// The tokens of `text`: comments (line, block — nested — and doc) are dropped, string, char
/// and number literals become [`Tok::Literal`], raw identifiers lose their `r#`.
pub fn tokenize(text: &str) -> Vec<Token> {
    let c: Vec<char> = text.chars().collect();
    let at = |k: usize| c.get(k).copied().unwrap_or('\0');
    let mut out = Vec::new();
    let (mut i, mut line) = (0, 1);
    while i < c.len() {
        let ch = c[i];
        if ch == '\n' {
            line += 1;
            i += 1;
        } else if ch.is_whitespace() {
            i += 1;
        } else if ch == '/' && at(i + 1) == '/' {
            while i < c.len() && c[i] != '\n' {
                i += 1;
            }
        } else if ch == '/' && at(i + 1) == '*' {
            let mut depth = 1;
            i += 2;
            while i < c.len() && depth > 0 {
                if c[i] == '\n' {
                    line += 1;
                }
                if c[i] == '/' && at(i + 1) == '*' {
                    depth += 1;
                    i += 2;
                } else if c[i] == '*' && at(i + 1) == '/' {
                    depth -= 1;
                    i += 2;
                } else {
                    i += 1;
                }
            }
        } else if ch == '"' {
            let start = line;
            i = skip_string(&c, i, &mut line);
            out.push(Token {
                tok: Tok::Literal,
                line: start,
            });
        } else if ch == '\'' {
            if at(i + 1) == '\\' {
                // An escaped char literal: '\n', '\'', '\u{2014}'.
                i += 3;
                while i < c.len() && c[i] != '\'' {
                    i += 1;
                }
                i += 1;
                out.push(Token {
                    tok: Tok::Literal,
                    line,
                });
            } else if at(i + 2) == '\'' {
                i += 3;
                out.push(Token {
                    tok: Tok::Literal,
                    line,
                });
            } else {
                i += 1;
                while i < c.len() && is_ident_char(c[i]) {
                    i += 1;
                }
                out.push(Token {
                    tok: Tok::Lifetime,
                    line,
                });
            }
        } else if ch.is_ascii_digit() {
            while i < c.len()
                && (is_ident_char(c[i]) || (c[i] == '.' && at(i + 1).is_ascii_digit()))
            {
                i += 1;
            }
            out.push(Token {
                tok: Tok::Literal,
                line,
            });
        } else if is_ident_start(ch) {
            let start = i;
            while i < c.len() && is_ident_char(c[i]) {
                i += 1;
            }
            let word: String = c[start..i].iter().collect();
            let raw_kind = matches!(word.as_str(), "r" | "br" | "cr");
            if matches!(word.as_str(), "b" | "c") && at(i) == '"' {
                let first = line;
                i = skip_string(&c, i, &mut line);
                out.push(Token {
                    tok: Tok::Literal,
                    line: first,
                });
            } else if word == "b" && at(i) == '\'' {
                // A byte literal: b'x', b'\n'.
                i += if at(i + 1) == '\\' { 3 } else { 2 };
                while i < c.len() && c[i] != '\'' {
                    i += 1;
                }
                i += 1;
                out.push(Token {
                    tok: Tok::Literal,
                    line,
                });
            } else if raw_kind && (at(i) == '"' || (at(i) == '#' && matches!(at(i + 1), '#' | '"')))
            {
                let first = line;
                i = skip_raw_string(&c, i, &mut line);
                out.push(Token {
                    tok: Tok::Literal,
                    line: first,
                });
            } else if word == "r" && at(i) == '#' && is_ident_start(at(i + 1)) {
                let start = i + 1;
                i = start;
                while i < c.len() && is_ident_char(c[i]) {
                    i += 1;
                }
                out.push(Token {
                    tok: Tok::Ident(c[start..i].iter().collect()),
                    line,
                });
            } else {
                out.push(Token {
                    tok: Tok::Ident(word),
                    line,
                });
            }
        } else if ch == ':' && at(i + 1) == ':' {
            out.push(Token {
                tok: Tok::Punct("::"),
                line,
            });
            i += 2;
        } else {
            let s = ch.to_string();
            let p = PUNCT.iter().find(|p| **p == s).copied().unwrap_or("?");
            out.push(Token {
                tok: Tok::Punct(p),
                line,
            });
            i += 1;
        }
    }
    out
}

/// Past the string literal whose opening quote is at `i`.
fn skip_string(c: &[char], mut i: usize, line: &mut usize) -> usize {
    i += 1;
    while i < c.len() {
        match c[i] {
            '\\' => {
                if c.get(i + 1) == Some(&'\n') {
                    *line += 1;
                }
                i += 2;
            }
            '"' => return i + 1,
            '\n' => {
                *line += 1;
                i += 1;
            }
            _ => i += 1,
        }
    }
    i
}

/// Past the raw string whose hashes or opening quote start at `i` (after the `r`).
fn skip_raw_string(c: &[char], mut i: usize, line: &mut usize) -> usize {
    let mut hashes = 0;
    while c.get(i) == Some(&'#') {
        hashes += 1;
        i += 1;
    }
    i += 1; // the opening quote
    while i < c.len() {
        if c[i] == '\n' {
            *line += 1;
        }
        if c[i] == '"' && (1..=hashes).all(|k| c.get(i + k) == Some(&'#')) {
            return i + 1 + hashes;
        }
        i += 1;
    }
    i
}

/// The file's opening inner doc: the `//!` lines before its first item (blank lines and inner
/// attributes may come between), as (line, text after `//!`).
pub fn opening_doc(text: &str) -> Vec<(usize, String)> {
    let mut doc = Vec::new();
    for (n, raw) in text.lines().enumerate() {
        let line = raw.trim_start();
        if let Some(rest) = line.strip_prefix("//!") {
            doc.push((n + 1, rest.strip_prefix(' ').unwrap_or(rest).to_string()));
        } else if !(line.is_empty() || line.starts_with("#![")) {
            break;
        }
    }
    doc
}

#[cfg(test)]
mod tests {
    use super::*;

    fn idents(text: &str) -> Vec<String> {
        tokenize(text)
            .into_iter()
            .filter_map(|t| t.ident().map(str::to_string))
            .collect()
    }

    #[test]
    fn comments_and_literals_hide_their_words() {
        let text = r###"
            // crate::http in a comment
            /* crate::http /* nested */ still a comment */
            let a = "crate::http"; let b = r#"crate::"http""#; let c = b"axum";
            let d = '"'; let e = '\''; let f: &'static str = "x"; let g = r#axum;
        "###;
        let words = idents(text);
        assert!(!words.contains(&"http".to_string()), "{words:?}");
        assert_eq!(
            words.iter().filter(|w| *w == "axum").count(),
            1,
            "{words:?}"
        );
        assert!(words.contains(&"g".to_string()), "{words:?}");
    }

    #[test]
    fn lines_survive_multi_line_literals() {
        let toks = tokenize("let s = \"a\nb\nc\";\nfoo");
        assert_eq!(toks.last().unwrap().line, 4);
    }
}
