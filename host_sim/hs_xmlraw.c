/* hs_xmlraw.c - see hs_xmlraw.h. */
#include "hs_xmlraw.h"

#include <string.h>

int hs_xml_raw_has_ref(XML_Parser xp)
{
    int offset = 0, size = 0;
    const char *buf = XML_GetInputContext(xp, &offset, &size);
    int count = XML_GetCurrentByteCount(xp);
    if (buf == NULL || count <= 0 || offset < 0 || offset > size || count > size - offset)
        return 0; /* expat built without context bytes: nothing to check against */
    return memchr(buf + offset, '&', (size_t)count) != NULL;
}
