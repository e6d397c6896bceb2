# deploy/ives-pki (docs/security.md): it makes a CA, one identity per
# service, the governance and each service's permissions; keys are 0600;
# a second run without --force is refused and leaves the CA alone, --force
# makes a new one; the governance and every permissions document verify
# against the CA (and not against another CA); every permissions document
# grants exactly the topics its service prints (--print-topics): the road
# may publish ives_road_window and not ives_control; ives-lab repairs an
# interrupted remake (a CA key without its certificate) in its default
# folder only.
. "$IVES_SOURCE_DIR/tests/cli/lib.sh"
pki="$IVES_SOURCE_DIR/deploy/ives-pki"
services=$lab_services

"$pki" "$tmp/pki" >"$tmp/make.out" 2>"$tmp/make.err"
check_run "ives-pki makes a PKI" $? "$tmp/make.err"
missing=0
for f in ca.pem ca.key governance.xml governance.p7s format; do
    [ -s "$tmp/pki/$f" ] || { echo "  no $f"; missing=1; }
done
for s in $services; do
    for f in "$s.pem" "$s.key" "$s.permissions.xml" "$s.permissions.p7s" "$s.topics"; do
        [ -s "$tmp/pki/$f" ] || { echo "  no $f"; missing=1; }
    done
done
check "the CA, the governance, and a certificate, key and permissions per service" $missing
bad=0
for k in "$tmp"/pki/*.key; do
    [ "$(stat -c %a "$k")" = 600 ] || { echo "  $k: mode $(stat -c %a "$k")"; bad=1; }
done
[ "$(stat -c %a "$tmp/pki")" = 700 ] || bad=1
check "keys are 0600, the folder 0700" $bad
[ -z "$(find "$tmp/pki" -name '.ives-pki.*')" ]
check "no scratch folder left" $?

cp "$tmp/pki/ca.pem" "$tmp/ca.first"
"$pki" "$tmp/pki" >/dev/null 2>"$tmp/again.err"
st=$?
[ $st -eq 1 ] && grep -q "already holds a CA" "$tmp/again.err" && cmp -s "$tmp/ca.first" "$tmp/pki/ca.pem"
check "a second run without --force is refused (exit 1, CA unchanged)" $?
"$pki" "$tmp/pki" --force >/dev/null 2>"$tmp/force.err"
check_run "--force remakes it" $? "$tmp/force.err"
! cmp -s "$tmp/ca.first" "$tmp/pki/ca.pem"
check "--force made a new CA" $?

# signatures: against this CA, and not against another
bad=0
for d in governance $(for s in $services; do echo "$s.permissions"; done); do
    # what was signed is the XML beside it (-text: a text/plain part, CRLF lines)
    openssl smime -verify -text -in "$tmp/pki/$d.p7s" -CAfile "$tmp/pki/ca.pem" -out "$tmp/$d.signed" 2>/dev/null &&
        tr -d '\r' <"$tmp/$d.signed" | cmp -s - "$tmp/pki/$d.xml" || { echo "  $d.p7s does not verify"; bad=1; }
done
for s in $services; do
    openssl verify -CAfile "$tmp/pki/ca.pem" "$tmp/pki/$s.pem" >/dev/null 2>&1 || { echo "  $s.pem"; bad=1; }
done
check "governance and permissions are signed by the CA, certificates issued by it" $bad
# another CA, its permissions pinned to one partition and domain
"$pki" "$tmp/other" --partition run-7 --domain 42 >/dev/null 2>"$tmp/other.err"
check_run "ives-pki makes another PKI" $? "$tmp/other.err"
! openssl smime -verify -in "$tmp/pki/road.permissions.p7s" -CAfile "$tmp/other/ca.pem" -out /dev/null 2>/dev/null
check "the road's permissions do not verify against another CA" $?

g="$tmp/pki/governance.xml"
grep -q "<allow_unauthenticated_participants>false<" "$g" &&
    grep -q "<enable_join_access_control>true<" "$g" &&
    grep -q "<discovery_protection_kind>ENCRYPT<" "$g" &&
    grep -q "<liveliness_protection_kind>ENCRYPT<" "$g" &&
    grep -q "<data_protection_kind>ENCRYPT<" "$g" &&
    grep -q "<metadata_protection_kind>SIGN<" "$g" &&
    grep -q "<enable_write_access_control>true<" "$g" && grep -q "<enable_read_access_control>true<" "$g"
check "governance: authentication and join control, discovery, liveliness and data encrypted, submessages signed" $?
"$pki" --format | cmp -s - "$tmp/pki/format"
check "the PKI records its format" $?

# granted KIND FILE: the topics of the <KIND> rule of a permissions document
granted() {
    awk -v k="$1" '$0 ~ "<" k ">" { on = 1 } $0 ~ "</" k ">" { on = 0 }
        on && /<topic>/ { sub(/.*<topic>/, ""); sub(/<\/topic>.*/, ""); print }' "$2" | sort
}
bad=0
for s in $services; do
    "$IVES_BIN/ives-$s" --print-topics >"$tmp/$s.printed" || bad=1
    for kind in publish subscribe; do
        awk -v k="$kind" '$1 == k { print $2 }' "$tmp/$s.printed" | sort >"$tmp/$s.$kind.want"
        granted "$kind" "$tmp/pki/$s.permissions.xml" >"$tmp/$s.$kind.got"
        cmp -s "$tmp/$s.$kind.want" "$tmp/$s.$kind.got" || { echo "  $s $kind differs"; bad=1; }
    done
    subject=$(openssl x509 -noout -subject -nameopt RFC2253 -in "$tmp/pki/$s.pem")
    grep -q "<subject_name>${subject#subject=}</subject_name>" "$tmp/pki/$s.permissions.xml" ||
        { echo "  $s: subject"; bad=1; }
done
check "each service's permissions grant exactly what it prints, for its own subject" $bad
granted publish "$tmp/pki/road.permissions.xml" | grep -qx ives_road_window
check "the road may publish ives_road_window" $?
! granted publish "$tmp/pki/road.permissions.xml" | grep -qx ives_control &&
    ! grep -q "ives_control" "$tmp/pki/road.permissions.xml"
check "the road may neither publish nor subscribe ives_control" $?
granted publish "$tmp/pki/controller.permissions.xml" | grep -qx ives_control
check "the controller may publish ives_control (the check can see it)" $?
granted subscribe "$tmp/pki/recorder.permissions.xml" | grep -qx ives_control_batch &&
    granted subscribe "$tmp/pki/recorder.permissions.xml" | grep -qx ives_control
check "the recorder may subscribe the copy ives_control_batch, and ives_control (an external controller's)" $?
granted publish "$tmp/pki/controller.permissions.xml" | grep -qx ives_control_batch
check "the controller may publish the copy ives_control_batch" $?
grep -q "<default>DENY</default>" "$tmp/pki/road.permissions.xml"
check "anything else is denied" $?

grep -q "<partition>run-7</partition>" "$tmp/other/plant.permissions.xml" &&
    grep -q "<min>42</min><max>42</max>" "$tmp/other/plant.permissions.xml"
check "--partition and --domain pin the permissions" $?

# an interrupted --force: the CA key is there, its certificate is not
mkdir -p "$tmp/cache/ives-lab"
cp -a "$tmp/pki" "$tmp/cache/ives-lab/pki" && cp -a "$tmp/pki" "$tmp/named"
rm -f "$tmp/cache/ives-lab/pki/ca.pem" "$tmp/named/ca.pem"
XDG_CACHE_HOME="$tmp/cache" "$lab" env road >/dev/null 2>"$tmp/repair.err"
check_run "ives-lab repairs its default folder" $? "$tmp/repair.err"
[ -s "$tmp/cache/ives-lab/pki/ca.pem" ] && ! cmp -s "$tmp/pki/ca.key" "$tmp/cache/ives-lab/pki/ca.key"
check "with a new CA" $?
"$lab" env road --pki "$tmp/named" >/dev/null 2>"$tmp/named.err"; st=$?
[ $st -eq 1 ] && grep -q "already holds a CA" "$tmp/named.err" && cmp -s "$tmp/pki/ca.key" "$tmp/named/ca.key"
check "a folder named with --pki is refused (exit 1) and left alone" $?

"$pki" >/dev/null 2>&1; st=$?
[ $st -eq 2 ]; check "no folder: exit 2" $?
"$pki" "$tmp/x" --domain 231 >/dev/null 2>"$tmp/d.err"; st=$?
[ $st -eq 2 ] && grep -q "0 to 230" "$tmp/d.err" && [ ! -e "$tmp/x" ]
check "--domain 231 refused (exit 2), nothing made" $?
"$pki" "$tmp/y" --partition 'a b' >/dev/null 2>&1; st=$?
[ $st -eq 2 ]; check "a bad --partition: exit 2" $?

# --add-composition: one identity for the composed services, signed by the
# PKI's CA, granting the union of their topics and nothing else
"$pki" "$tmp/pki" --add-composition plant,srm >/dev/null 2>"$tmp/comp.err"
check_run "--add-composition plant,srm exits 0" $? "$tmp/comp.err"
id="$tmp/pki/compose-srm-plant"
openssl verify -CAfile "$tmp/pki/ca.pem" "$id.pem" >/dev/null 2>&1
check "its certificate (the table's order: compose-srm-plant) is signed by the PKI's CA" $?
"$IVES_BIN/ives-srm" --print-topics >"$tmp/u" && "$IVES_BIN/ives-plant" --print-topics >>"$tmp/u"
sort -u "$tmp/u" | cmp -s - "$id.topics"; check "its topics are the union of the srm's and the plant's" $?
openssl smime -verify -in "$id.permissions.p7s" -CAfile "$tmp/pki/ca.pem" -text >/dev/null 2>&1 &&
    grep -q "<subject_name>CN=ives-compose-srm-plant,O=IVES lab</subject_name>" "$id.permissions.xml" &&
    ! grep -q "ives_road_window" "$id.permissions.xml"
check "its permissions, signed by the CA, name it and grant no other service's topic" $?
# in the PKI's own scope: "$tmp/other" was made for run-7 on domain 42
"$pki" "$tmp/other" --add-composition tire >/dev/null 2>&1 &&
    grep -q "<partition>run-7</partition>" "$tmp/other/compose-tire.permissions.xml" &&
    grep -q "<min>42</min><max>42</max>" "$tmp/other/compose-tire.permissions.xml" &&
    "$IVES_BIN/ives-tire" --print-topics | sort -u | cmp -s - "$tmp/other/compose-tire.topics"
check "a composition of one service, in the PKI's partition and domain, its topics sorted" $?
# a new CA removes the compositions of the old, which it would not sign
"$pki" "$tmp/other" --force --partition run-7 --domain 42 >/dev/null 2>&1 && [ ! -e "$tmp/other/compose-tire.pem" ]
check "--force removes the compositions' identities of the old CA" $?
"$pki" "$tmp/none" --add-composition srm,plant >/dev/null 2>"$tmp/nc.err"; st=$?
[ $st -eq 1 ] && grep -q "holds no CA" "$tmp/nc.err" && [ ! -e "$tmp/none/compose-srm-plant.pem" ]
check "--add-composition without a CA: exit 1, nothing made" $?
"$pki" "$tmp/pki" --add-composition srm,wheel >/dev/null 2>"$tmp/bc.err"; st=$?
[ $st -eq 2 ] && grep -q 'no service "wheel"' "$tmp/bc.err"
check "--add-composition srm,wheel: exit 2" $?
"$pki" "$tmp/pki" --add-composition srm,srm >/dev/null 2>&1; st=$?
[ $st -eq 2 ]; check "--add-composition srm,srm: exit 2" $?
finish
