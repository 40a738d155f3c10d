//! Browser bindings of tetherdem (built in the browser issue).
