// docs/design.md §5 and docs/page.md §4
