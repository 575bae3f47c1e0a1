//! Text from untrusted input on its way to a terminal: every error and warning line passes
//! through [`terminal_safe`] before it is printed.

/// `s` safe to print and short to read:
/// - control characters (an escape sequence, a carriage return, a NUL) and the invisible
///   format characters that reorder or break lines (bidirectional overrides, U+2028/2029,
///   zero-width marks, the byte-order mark) are written as escapes (`\u{1b}`, `\u{202e}`);
///   the line breaks between the lines of a multi-error message stay;
/// - a number written with more than 17 significant characters (a value echoed from serde as
///   300 decimal digits) is written in short form (`1e-308`);
/// - a run of more than 200 non-space characters (a 100,000-character token from a damaged
///   file) is cut, saying how long it was.
pub fn terminal_safe(s: &str) -> String {
    let mut out = String::with_capacity(s.len());
    let mut token = String::new();
    let flush = |token: &mut String, out: &mut String| {
        out.push_str(&short_token(token));
        token.clear();
    };
    let chars: Vec<char> = s.chars().collect();
    for (i, &c) in chars.iter().enumerate() {
        // A line break stays only where a multi-error message continues ("\n  "): one inside
        // a quoted value could forge a line of its own.
        if c == '\n' && chars.get(i + 1) == Some(&' ') && chars.get(i + 2) == Some(&' ') {
            flush(&mut token, &mut out);
            out.push('\n');
        } else if c == ' ' || c == '\t' {
            flush(&mut token, &mut out);
            out.push(c);
        } else if c.is_control() || is_hidden(c) {
            token.push_str(&c.escape_unicode().to_string());
        } else {
            token.push(c);
        }
    }
    flush(&mut token, &mut out);
    out
}

/// Format characters that change how a line reads without showing themselves.
fn is_hidden(c: char) -> bool {
    matches!(c,
        '\u{200b}'..='\u{200f}' | '\u{2028}'..='\u{202e}' | '\u{2060}'..='\u{2069}' | '\u{feff}')
}

/// One whitespace-free token: every decimal number in it written with more than 17 digits in
/// short form, then the token cut if still overlong.
fn short_token(t: &str) -> String {
    let chars: Vec<char> = t.chars().collect();
    let mut out = String::with_capacity(t.len());
    let mut i = 0;
    while i < chars.len() {
        // A number: [-]digits[.digits][e[±]digits], starting at a digit (or '-' before one).
        let starts = chars[i].is_ascii_digit()
            || (chars[i] == '-' && chars.get(i + 1).is_some_and(char::is_ascii_digit));
        if !starts {
            out.push(chars[i]);
            i += 1;
            continue;
        }
        let mut j = i + 1;
        while j < chars.len() && (chars[j].is_ascii_digit() || chars[j] == '.') {
            j += 1;
        }
        if j < chars.len() && (chars[j] == 'e' || chars[j] == 'E') {
            let mut k = j + 1;
            if k < chars.len() && (chars[k] == '+' || chars[k] == '-') {
                k += 1;
            }
            if k < chars.len() && chars[k].is_ascii_digit() {
                while k < chars.len() && chars[k].is_ascii_digit() {
                    k += 1;
                }
                j = k;
            }
        }
        let num: String = chars[i..j].iter().collect();
        let digits = num.chars().filter(char::is_ascii_digit).count();
        match num.parse::<f64>() {
            Ok(x) if digits > 17 => out.push_str(&format!("{x:e}")),
            _ => out.push_str(&num),
        }
        i = j;
    }
    let n = out.chars().count();
    if n > 200 {
        let head: String = out.chars().take(60).collect();
        return format!("{head}… ({n} characters)");
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn escapes_shortens_and_cuts() {
        assert_eq!(terminal_safe("a\u{1b}[31mb"), "a\\u{1b}[31mb");
        assert_eq!(terminal_safe("x\u{202e}y"), "x\\u{202e}y");
        assert_eq!(terminal_safe("two\n  lines"), "two\n  lines");
        assert_eq!(
            terminal_safe("a\r\nerror: forged"),
            "a\\u{d}\\u{a}error: forged"
        );
        let tiny = format!("0.{}1", "0".repeat(307));
        assert_eq!(
            terminal_safe(&format!("got `{tiny}`, expected u64")),
            "got `1e-308`, expected u64"
        );
        assert_eq!(
            terminal_safe("value 1000000000000000000000 N"),
            "value 1e21 N"
        );
        assert_eq!(
            terminal_safe("range [0.5, 12.25] ok"),
            "range [0.5, 12.25] ok"
        );
        let long = "z".repeat(1000);
        assert!(terminal_safe(&long).ends_with("(1000 characters)"));
        // Dotted keys and versions are not numbers.
        assert_eq!(
            terminal_safe("rocket.aero.mach[3]: x"),
            "rocket.aero.mach[3]: x"
        );
    }
}
