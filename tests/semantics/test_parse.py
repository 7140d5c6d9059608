"""The answer parser: one JSON object, every listed number once, integers 0..10."""

from __future__ import annotations

import pytest

from impact.semantics.errors import AnswerError
from impact.semantics.parse import parse_costs

NUMBERS = (1, 2, 3)


@pytest.mark.parametrize(
    "text",
    [
        '{"1": 9, "2": 3, "3": 0}',
        '  {"3": 0, "1": 9, "2": 3}\n',
        '```json\n{"1": 9, "2": 3, "3": 0}\n```',
        '```\n{"1": 9, "2": 3, "3": 0}```',
        'Here are the costs:\n```json\n{"1": 9, "2": 3, "3": 0}\n```\nThe glass is fragile.',
        'Sure! {"1": 9, "2": 3, "3": 0} Let me know if you need more.',
        '{"1": 9, "2": 3, "3": 0}\n\nThe wine glass {1} is the most fragile.',
    ],
)
def test_accepts_json_alone_fenced_or_inside_text(text):
    assert parse_costs(text, NUMBERS) == {1: 9, 2: 3, 3: 0}


@pytest.mark.parametrize(
    ("text", "message"),
    [
        ("", "empty"),
        ("The wine glass is fragile.", "no JSON object"),
        ('{"1": 9, "2": 3}', "missing objects 3"),
        ('{"1": 9, "2": 3, "3": 0, "4": 2}', "objects that were not listed: 4"),
        ('{"1": 11, "2": 3, "3": 0}', "cost of object 1 is 11, outside 0..10"),
        ('{"1": -1, "2": 3, "3": 0}', "cost of object 1 is -1, outside 0..10"),
        ('{"1": 9.0, "2": 3, "3": 0}', "cost of object 1 is 9.0, not an integer"),
        ('{"1": "9", "2": 3, "3": 0}', 'cost of object 1 is "9", not an integer'),
        ('{"1": true, "2": 3, "3": 0}', "cost of object 1 is true, not an integer"),
        ('{"1": 9, "1": 8, "2": 3, "3": 0}', 'object "1" appears more than once'),
        ('{"wine glass": 9, "2": 3, "3": 0}', "keys that are not object numbers: 'wine glass'"),
        ('{"costs": {"1": 9, "2": 3, "3": 0}}', "keys that are not object numbers"),
        ("[9, 3, 0]", "not an object"),
        ("{'1': 9, '2': 3, '3': 0}", "not valid JSON"),
        ('{"1": 9, "2": 3, "3": 0,}', "not valid JSON"),
        ('{"1": 9, "2": 3} and {"3": 0}', "2 JSON objects"),
        ('```json\n{"1": 9}\n```\n```json\n{"2": 3}\n```', "2 code blocks"),
    ],
)
def test_rejects_everything_looser_with_a_message_that_says_why(text, message):
    with pytest.raises(AnswerError, match=None) as err:
        parse_costs(text, NUMBERS)
    assert message in str(err.value)


def test_reports_every_problem_at_once():
    with pytest.raises(AnswerError) as err:
        parse_costs('{"1": 12, "4": 1}', NUMBERS)
    text = str(err.value)
    assert "missing objects 2, 3" in text
    assert "objects that were not listed: 4" in text
    assert "cost of object 1 is 12" in text


def test_braces_inside_strings_do_not_confuse_the_object_finder():
    text = 'Note: "{not an object}" -> {"1": 1, "2": 2, "3": 3, "note": "}"}'
    with pytest.raises(AnswerError, match="keys that are not object numbers: 'note'"):
        parse_costs(text, NUMBERS)


@pytest.mark.parametrize(
    "text",
    [
        "[" * 100_000,
        '{"1": ' + "[" * 40_000 + "]" * 40_000 + "}",
        "```json\n" + '{"a":' * 15_000 + "1" + "}" * 15_000 + "\n```",
        "Here: " + '{"a":' * 15_000 + "1" + "}" * 15_000,
    ],
    ids=["lists", "inside an object", "fenced", "inside prose"],
)
def test_deeply_nested_answer_is_an_answer_error_not_a_crash(text):
    with pytest.raises(AnswerError, match="nested too deeply"):
        parse_costs(text, NUMBERS)


def test_huge_answer_is_an_answer_error():
    with pytest.raises(AnswerError, match="characters long; expected one short JSON object"):
        parse_costs('{"1": 9, "2": 3, "3": 0}' + " " * 200_000 + "x", NUMBERS)
