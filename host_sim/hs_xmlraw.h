/*
 * hs_xmlraw.h - what expat does not say: whether the text or the start tag
 * it is reporting was written with a character or entity reference.
 *
 * expat hands `&#49;0` to the character-data handler as "1" then "0", and
 * `x="&#49;0"` as the attribute "10", so a number written with references
 * would pass the strict number rules. The raw bytes of the current event
 * (XML_GetInputContext) show the '&'. Numbers must be written as digits.
 */
#ifndef HS_XMLRAW_H
#define HS_XMLRAW_H

#include <expat.h>

/* 1 if the raw text of the current event (a start tag, or a piece of
 * character data) holds a '&', i.e. a reference; 0 if not or unknown. */
int hs_xml_raw_has_ref(XML_Parser xp);

#endif /* HS_XMLRAW_H */
